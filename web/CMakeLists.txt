# reach-web: the browser front end (web/API.md). A gRPC client of reach-server and a reader of
# the runs folder; the page itself is web/static with libraries from web/node_modules.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

add_library(reach_web STATIC
  src/agent_trials.cc
  src/api_routes.cc
  src/base64.cc
  src/control_routes.cc
  src/live_updates.cc
  src/request_body.cc
  src/request_checks.cc
  src/request_origin.cc
  src/run_folder.cc
  src/sim_client.cc
  src/trainer_processes.cc
  src/web_server.cc)
target_include_directories(reach_web PUBLIC include)
target_link_libraries(reach_web
  PUBLIC reach_common nlohmann_json::nlohmann_json
  PRIVATE reach_agent_server_envs reach_proto reach_rpc_client gRPC::grpc++ PkgConfig::HTTPLIB)

add_executable(reach-web src/main.cc)
target_compile_definitions(reach-web PRIVATE REACH_SOURCE_ROOT="${REACH_SOURCE_ROOT}")
target_link_libraries(reach-web PRIVATE reach_web CLI11::CLI11)
