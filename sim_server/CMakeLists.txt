# Simulation core (Bullet, URDF, scene; no gRPC) -> renderer (EGL; no Bullet) -> service (gRPC).
add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(service)
