# The trainer: core (no gRPC) always; the gRPC environment and the app when present.
add_subdirectory(core)
foreach(dir env app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
