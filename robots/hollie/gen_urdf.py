"""Writes hollie.urdf from the facts (joint positions, axes, limits, masses) and primitive-shape
inertia formulas. Run: python3 robots/hollie/gen_urdf.py"""
import os
import math
pitch_yaw = math.atan2(0.0523359, 0.99863)
H = (0, math.pi/2, pitch_yaw)   # rpy laying a z-cylinder along the pitch axis
def cyl_I(m, r, L): return (m*(3*r*r+L*L)/12, m*(3*r*r+L*L)/12, m*r*r/2)
def box_I(m, x, y, z): return (m*(y*y+z*z)/12, m*(x*x+z*z)/12, m*(x*x+y*y)/12)
def f(v): return " ".join("%.9g" % x for x in v)
GREY='arm_grey'; DARK='joint_dark'; HAND='hand_light'
out=[]
w=out.append
w('<?xml version="1.0"?>')
w('<!-- HoLLiE 6-DoF arm and a simple hand, written from /work/shared/hollie-facts.md.')
w('     Model frame = root link "hollie_root"; every link frame is parallel to it at q = 0, so joint')
w('     origins are differences of the facts\' joint positions (rpy 0). The scene turns this frame by')
w('     yaw = pi into the world. Geometry is primitives (the original meshes are not public).')
w('     Inertias are solid-body formulas for the primitive that carries the link\'s mass:')
w('     cylinder ixx = iyy = m (3 r^2 + L^2) / 12, izz = m r^2 / 2; box ixx = m (y^2 + z^2) / 12 etc.,')
w('     in the inertial frame (rpy of that primitive). The loader merges fixed children into their parent.')
w('     Hand: boxes are drawn, one enclosing cylinder collides. Colours: grey arm, dark joints, never')
w('     blue (the camera finds the target by its blue colour). -->')
w('<robot name="hollie">')
w('  <material name="%s"><color rgba="0.62 0.62 0.64 1"/></material>' % GREY)
w('  <material name="%s"><color rgba="0.28 0.28 0.30 1"/></material>' % DARK)
w('  <material name="%s"><color rgba="0.80 0.78 0.74 1"/></material>' % HAND)
def link(name, mass=None, shapes=(), inertial_shape=None):
    w('  <link name="%s">' % name)
    if mass is not None:
        kind, size, xyz, rpy = inertial_shape
        I = cyl_I(mass, *size) if kind == 'cylinder' else box_I(mass, *size)
        w('    <inertial>')
        w('      <origin xyz="%s" rpy="%s"/>' % (f(xyz), f(rpy)))
        w('      <mass value="%.9g"/>' % mass)
        w('      <inertia ixx="%.6g" ixy="0" ixz="0" iyy="%.6g" iyz="0" izz="%.6g"/>' % I)
        w('    </inertial>')
    for shape in shapes:
        kind, size, xyz, rpy, mat = shape[:5]
        tags = shape[5] if len(shape) > 5 else ('visual', 'collision')
        g = ('<cylinder radius="%.9g" length="%.9g"/>' % size) if kind == 'cylinder' else ('<box size="%s"/>' % f(size))
        for tag in tags:
            w('    <%s>' % tag)
            w('      <origin xyz="%s" rpy="%s"/>' % (f(xyz), f(rpy)))
            w('      <geometry>%s</geometry>' % g)
            if tag == 'visual': w('      <material name="%s"/>' % mat)
            w('    </%s>' % tag)
    w('  </link>')
def joint(name, typ, parent, child, xyz, axis=None, lower=None, upper=None, vel=None):
    w('  <joint name="%s" type="%s">' % (name, typ))
    w('    <parent link="%s"/>' % parent)
    w('    <child link="%s"/>' % child)
    w('    <origin xyz="%s" rpy="0 0 0"/>' % f(xyz))
    if axis is not None:
        n = math.sqrt(sum(a*a for a in axis)); axis = [a/n for a in axis]
        w('    <axis xyz="%s"/>' % f(axis))
        w('    <limit lower="%.10g" upper="%.10g" effort="1000" velocity="%g"/>' % (lower, upper, vel))
        w('    <dynamics damping="1" friction="0"/>')
    w('  </joint>')
P = math.pi
J = {1:(0,-0.4,1.11),2:(0,-0.4,1.11),3:(0,-0.4,1.46),4:(0,-0.4,1.46),5:(-0.00525574,-0.400275,1.765),6:(-0.00525574,-0.400275,1.765)}
AX = {1:(0,0,1),2:(0.99863,0.0523359,0),3:(-0.99863,-0.0523361,0),4:(0,0,1),5:(-0.99863,-0.0523362,0),6:(0,0,1)}
LIM = {1:P,2:1.5707963,3:2.748893572,4:P,5:2.617993878,6:P}
VEL = {1:10,2:1,3:10,4:10,5:1,6:1}
MASS = {1:0.29364,2:1.68311,3:2.1,4:1.68311,5:0.807,6:0.819}
base=(0,-0.4,1.0)
flange=(-0.00525573,-0.400276,1.865)
ee=(-0.0184,-0.40096,2.02504)
sub=lambda a,b: tuple(x-y for x,y in zip(a,b))
link('hollie_root')
joint('arm_base_mount','fixed','hollie_root','arm_base',base)
s=('cylinder',(0.06,0.11),(0,0,0.055),(0,0,0),DARK)
link('arm_base',4.0,[s],s[:4])
joint('joint1','revolute','arm_base','link1',sub(J[1],base),AX[1],-LIM[1],LIM[1],VEL[1])
s=('cylinder',(0.06,0.14),(0,0,0),H,DARK); link('link1',MASS[1],[s],s[:4])
joint('joint2','revolute','link1','link2',sub(J[2],J[1]),AX[2],-LIM[2],LIM[2],VEL[2])
s=('cylinder',(0.05,0.23),(0,0,0.175),(0,0,0),GREY); link('link2',MASS[2],[s],s[:4])
joint('joint3','revolute','link2','link3',sub(J[3],J[2]),AX[3],-LIM[3],LIM[3],VEL[3])
s=('cylinder',(0.055,0.13),(0,0,0),H,DARK); link('link3',MASS[3],[s],s[:4])
joint('joint4','revolute','link3','link4',sub(J[4],J[3]),AX[4],-LIM[4],LIM[4],VEL[4])
s=('cylinder',(0.045,0.205),(0,0,0.1575),(0,0,0),GREY); link('link4',MASS[4],[s],s[:4])
joint('joint5','revolute','link4','link5',sub(J[5],J[4]),AX[5],-LIM[5],LIM[5],VEL[5])
s=('cylinder',(0.045,0.11),(0,0,0),H,DARK); link('link5',MASS[5],[s],s[:4])
joint('joint6','revolute','link5','link6',sub(J[6],J[5]),AX[6],-LIM[6],LIM[6],VEL[6])
s=('cylinder',(0.04,0.055),(0,0,0.0725),(0,0,0),GREY); link('link6',MASS[6],[s],s[:4])
joint('flange_joint','fixed','link6','flange',sub(flange,J[6]))
link('flange')
eo=sub(ee,flange)
joint('palm_joint','fixed','flange','palm',(0,0,0))
s=('box',(0.08,0.03,0.09),(0,0,0.045),(0,0,0),HAND,('visual',))
# One cylinder around palm and fingers collides for the whole hand: it is symmetric about the
# joint-6 axis, so a hand pressed onto the table does not rock on box corners.
hc=('cylinder',(0.045,eo[2]),(eo[0]/2,eo[1]/2,eo[2]/2),(0,0,0),HAND,('collision',))
link('palm',0.06,[s,hc],s[:4])
fingers={'finger_ring':(eo[0]-0.025,eo[1]),'finger_middle':(eo[0],eo[1]),'finger_index':(eo[0]+0.025,eo[1])}
for name,(x,y) in fingers.items():
    joint(name+'_joint','fixed','palm',name,(x,y,0.09))
    s=('box',(0.016,0.016,eo[2]-0.09),(0,0,(eo[2]-0.09)/2),(0,0,0),HAND,('visual',)); link(name,0.01,[s],s[:4])
joint('thumb_joint','fixed','palm','finger_thumb',(0.04,0.0,0.03))
s=('box',(0.016,0.016,0.06),(0.0,0,0.03),(0,0.6,0),HAND,('visual',)); link('finger_thumb',0.01,[s],s[:4])
joint('ee_joint','fixed','finger_middle','ee',(0,0,eo[2]-0.09))
link('ee')
w('</robot>')
open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'hollie.urdf'), 'w').write("\n".join(out)+"\n")
