# External planners over gRPC (Debian's libgrpc++-dev and
# protobuf-compiler-grpc). gRPC and protobuf are private to this target.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_program(GTRS_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(proto ${CMAKE_CURRENT_SOURCE_DIR}/gtrs_planner.proto)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${gen})
add_custom_command(
  OUTPUT ${gen}/gtrs_planner.pb.cc ${gen}/gtrs_planner.pb.h
         ${gen}/gtrs_planner.grpc.pb.cc ${gen}/gtrs_planner.grpc.pb.h
  COMMAND ${Protobuf_PROTOC_EXECUTABLE} --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
          --cpp_out=${gen} --grpc_out=${gen} --plugin=protoc-gen-grpc=${GTRS_GRPC_CPP_PLUGIN}
          ${proto}
  DEPENDS ${proto}
  COMMENT "protoc: gtrs_planner.proto (C++)")

add_library(gtrs_planner_external
  external_planner.cc
  ${gen}/gtrs_planner.pb.cc
  ${gen}/gtrs_planner.grpc.pb.cc
)
target_include_directories(gtrs_planner_external PRIVATE ${gen})
target_link_libraries(gtrs_planner_external
  PUBLIC gtrs_planner gtrs_core
  PRIVATE gRPC::grpc++ protobuf::libprotobuf)

# The Python messages, next to the gtrs_bench package in the build tree.
if(DEFINED GTRS_PYTHON_PACKAGE_DIR)
  add_custom_command(
    OUTPUT ${GTRS_PYTHON_PACKAGE_DIR}/gtrs_planner_pb2.py
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GTRS_PYTHON_PACKAGE_DIR}
    COMMAND ${Protobuf_PROTOC_EXECUTABLE} --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
            --python_out=${GTRS_PYTHON_PACKAGE_DIR} ${proto}
    DEPENDS ${proto}
    COMMENT "protoc: gtrs_planner.proto (Python)")
  add_custom_target(gtrs_python_planner_messages ALL
    DEPENDS ${GTRS_PYTHON_PACKAGE_DIR}/gtrs_planner_pb2.py)
  install(FILES ${GTRS_PYTHON_PACKAGE_DIR}/gtrs_planner_pb2.py
          DESTINATION lib/python3/dist-packages/gtrs_bench)
endif()
