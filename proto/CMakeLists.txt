# Generates C++ for reach.v1 and the standard health/reflection protos (clients in tests use them).
set(GRPC_PROTO_ROOT /usr/share/grpc-proto CACHE PATH "Where the grpc-proto package keeps health.proto")
set(REACH_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${REACH_PROTO_OUT})

function(reach_generate_proto out_var root rel)
  get_filename_component(stem ${rel} NAME_WE)
  get_filename_component(dir ${rel} DIRECTORY)
  set(base ${REACH_PROTO_OUT}/${dir}/${stem})
  set(outs ${base}.pb.cc ${base}.pb.h ${base}.grpc.pb.cc ${base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc --proto_path=${root} --cpp_out=${REACH_PROTO_OUT}
            --grpc_out=${REACH_PROTO_OUT}
            --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin> ${root}/${rel}
    DEPENDS ${root}/${rel} protobuf::protoc
    COMMENT "protoc ${rel}")
  set(${out_var} ${outs} PARENT_SCOPE)
endfunction()

reach_generate_proto(REACH_SRCS ${CMAKE_CURRENT_SOURCE_DIR} reach/v1/reach.proto)
add_library(reach_proto STATIC ${REACH_SRCS})
target_include_directories(reach_proto SYSTEM PUBLIC ${REACH_PROTO_OUT})
target_compile_options(reach_proto PRIVATE -w)
target_link_libraries(reach_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

reach_generate_proto(HEALTH_SRCS ${GRPC_PROTO_ROOT} grpc/health/v1/health.proto)
reach_generate_proto(REFL_SRCS ${GRPC_PROTO_ROOT} grpc/reflection/v1alpha/reflection.proto)
add_library(reach_std_proto STATIC ${HEALTH_SRCS} ${REFL_SRCS})
target_include_directories(reach_std_proto SYSTEM PUBLIC ${REACH_PROTO_OUT})
target_compile_options(reach_std_proto PRIVATE -w)
target_link_libraries(reach_std_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
