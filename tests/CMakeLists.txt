# Each folder tests one layer. Integration tests find the server through REACH_SERVER_BIN.
foreach(dir common sim render service nn rl agent vision web)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
