#include "shaded_program.h"

#include <string>

#include "gl_program.h"

namespace reach::render {
namespace {

constexpr const char* kVertexMain = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_mvp;
uniform mat4 u_model;
uniform mat3 u_normal;
out vec3 v_normal;
out vec3 v_world;
void main() {
  v_normal = u_normal * a_normal;
#if NEEDS_WORLD
  v_world = (u_model * vec4(a_position, 1.0)).xyz;
#else
  v_world = vec3(0.0);
#endif
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

// view_conditions.h's formula, as cpu_renderer.cc's shade() computes it: keep the two in
// step, down to the order of the operations (the default light must give the bytes the fixed
// light gave, in both).
// Each feature is compiled in or out (#if), not switched by a uniform: llvmpipe runs both
// sides of a branch under an execution mask, so the fixed look would pay for the noise and the
// shadow lookup it never uses (twice the time per frame).
constexpr const char* kFragmentMain = R"(
in vec3 v_normal;
in vec3 v_world;
uniform vec4 u_color;
uniform vec3 u_to_light;
uniform vec3 u_light_colour;
uniform float u_ambient;
uniform float u_diffuse;
uniform vec3 u_specular;
uniform float u_shininess;
uniform vec3 u_eye;
out vec4 frag_color;
void main() {
  vec3 n = normalize(v_normal);
  float lambert = max(dot(n, u_to_light), 0.0);
  float s = 1.0;
#if SHADOWS
  if (lambert > 0.0) s = shadowLit(v_world, lambert);
#endif
  vec3 albedo = u_color.rgb;
#if TEXTURED
  albedo *= textureFactor(v_world);
#endif
  vec3 base = albedo * u_light_colour;
  vec3 rgb = base * (u_ambient + u_diffuse * (lambert * s));
#if SPECULAR
  if (lambert > 0.0) {
    vec3 h = normalize(u_to_light + normalize(u_eye - v_world));
    rgb += u_specular * (pow(max(dot(n, h), 0.0), u_shininess) * s);
  }
#endif
  frag_color = vec4(rgb, 1.0);
}
)";

}  // namespace

ShadedProgram::ShadedProgram(const ShadingFeatures& features) : features_(features) {
  const auto flag = [](const char* name, bool on) {
    return std::string("#define ") + name + (on ? " 1\n" : " 0\n");
  };
  std::string fragment = std::string("#version 330 core\n") + flag("SHADOWS", features.shadows) +
                         flag("TEXTURED", features.textured) + flag("SPECULAR", features.specular);
  if (features.textured) fragment += kSurfaceTextureGlsl;
  if (features.shadows) fragment += kShadowLookupGlsl;
  fragment += kFragmentMain;
  const bool world = features.shadows || features.textured || features.specular;
  const std::string vertex =
      std::string("#version 330 core\n") + flag("NEEDS_WORLD", world) + kVertexMain;
  program_ = buildProgram(vertex.c_str(), fragment.c_str());
  const auto at = [this](const char* name) { return glGetUniformLocation(program_, name); };
  mvp_ = at("u_mvp");
  model_ = at("u_model");
  normal_ = at("u_normal");
  color_ = at("u_color");
  to_light_ = at("u_to_light");
  light_colour_ = at("u_light_colour");
  ambient_ = at("u_ambient");
  diffuse_ = at("u_diffuse");
  specular_ = at("u_specular");
  shininess_ = at("u_shininess");
  eye_ = at("u_eye");
  shadow_map_ = at("u_shadow_map");
  shadow_from_world_ = at("u_shadow_from_world");
  shadow_side_ = at("u_shadow_side");
  shadow_bias_ = at("u_shadow_bias");
  tex_grain_ = at("u_tex_grain");
  tex_stains_ = at("u_tex_stains");
  tex_streak_scale_ = at("u_tex_streak_scale");
  tex_stain_scale_ = at("u_tex_stain_scale");
  tex_streak_seed_ = at("u_tex_streak_seed");
  tex_stain_seed_ = at("u_tex_stain_seed");
  glUseProgram(program_);
  glUniform1i(shadow_map_, static_cast<GLint>(kShadowUnit));
}

ShadedProgram::~ShadedProgram() { glDeleteProgram(program_); }

void ShadedProgram::use() const { glUseProgram(program_); }

void ShadedProgram::setFrame(const LightTerms& light, const Eigen::Vector3f& eye,
                             const LightCamera* shadow) const {
  glUniform3fv(to_light_, 1, light.to_light.data());
  glUniform3fv(light_colour_, 1, light.colour.data());
  glUniform1f(ambient_, light.ambient);
  glUniform1f(diffuse_, light.diffuse);
  glUniform3fv(specular_, 1, light.specular.data());
  glUniform1f(shininess_, light.shininess);
  glUniform3fv(eye_, 1, eye.data());
  if (shadow != nullptr) {
    const Eigen::Matrix4f m = shadow->window_from_world.cast<float>();
    glUniformMatrix4fv(shadow_from_world_, 1, GL_FALSE, m.data());
    glUniform1i(shadow_side_, shadow->side);
    glUniform2f(shadow_bias_, shadow->bias_constant, shadow->bias_slope);
  }
}

void ShadedProgram::setShape(const float* mvp, const float* model, const float* normal_matrix,
                             const float* rgba, const TextureTerms* texture) const {
  glUniformMatrix4fv(mvp_, 1, GL_FALSE, mvp);
  glUniformMatrix4fv(model_, 1, GL_FALSE, model);
  glUniformMatrix3fv(normal_, 1, GL_FALSE, normal_matrix);
  glUniform4fv(color_, 1, rgba);
  if (texture != nullptr) {
    glUniform1f(tex_grain_, texture->grain);
    glUniform1f(tex_stains_, texture->stains);
    glUniform3fv(tex_streak_scale_, 1, texture->streak_scale.data());
    glUniform1f(tex_stain_scale_, texture->stain_scale);
    glUniform1ui(tex_streak_seed_, texture->streak_seed);
    glUniform1ui(tex_stain_seed_, texture->stain_seed);
  }
}

}  // namespace reach::render
