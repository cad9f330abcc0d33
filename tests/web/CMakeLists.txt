# reach-web: the JSON API against a real reach-server and reach-agent (web_api_test), and the
# page in headless Chromium (browser_test, when Chromium and web/node_modules are there).
if(NOT TARGET reach_web)
  return()
endif()
add_executable(web_api_test web_api_test.cc web_test_support.cc)
target_link_libraries(web_api_test PRIVATE reach_web reach_test_server reach_common
  nlohmann_json::nlohmann_json PkgConfig::HTTPLIB GTest::gtest_main Threads::Threads)
target_compile_definitions(web_api_test PRIVATE REACH_SOURCE_ROOT="${REACH_SOURCE_ROOT}"
  REACH_AGENT_BIN="$<TARGET_FILE:reach-agent>")
add_dependencies(web_api_test reach-agent reach-server)
gtest_discover_tests(web_api_test PROPERTIES TIMEOUT 300)

# reach-web as a process of its own against hostile requests (its CPU read from /proc).
add_executable(web_limits_test web_limits_test.cc)
target_link_libraries(web_limits_test PRIVATE reach_agent_app reach_common
  nlohmann_json::nlohmann_json PkgConfig::HTTPLIB GTest::gtest_main Threads::Threads)
target_compile_definitions(web_limits_test PRIVATE REACH_SOURCE_ROOT="${REACH_SOURCE_ROOT}"
  REACH_WEB_BIN="$<TARGET_FILE:reach-web>")
add_dependencies(web_limits_test reach-web)
gtest_discover_tests(web_limits_test PROPERTIES TIMEOUT 300)

add_test(NAME web_browser_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE_DIR:reach-web> ${REACH_SOURCE_ROOT}
          ${CMAKE_BINARY_DIR}/web-screenshots)
set_tests_properties(web_browser_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
