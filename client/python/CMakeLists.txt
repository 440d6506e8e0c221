# The Python client package, assembled in the build tree (build/client/python): its sources
# copied from here and its wire stubs (locus/v1/*_pb2.py, *_pb2_grpc.py) generated from the
# same .proto files as the C++ ones. `pip install build/client/python` installs it.
find_program(LOCUS_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)

set(_package_dir ${CMAKE_CURRENT_BINARY_DIR})
foreach(source pyproject.toml locus/__init__.py locus/client.py locus/frames.py
               locus/geometry.py locus/maps.py)
  configure_file(${source} ${_package_dir}/${source} COPYONLY)
endforeach()

set(_protos geometry frame elevation_map terrain_map_service)
set(_proto_files)
set(_stubs ${_package_dir}/locus/v1/__init__.py)
foreach(name ${_protos})
  list(APPEND _proto_files ${PROJECT_SOURCE_DIR}/proto/locus/v1/${name}.proto)
  list(APPEND _stubs ${_package_dir}/locus/v1/${name}_pb2.py
                     ${_package_dir}/locus/v1/${name}_pb2_grpc.py)
endforeach()
add_custom_command(
  OUTPUT ${_stubs}
  COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto
          --python_out=${_package_dir} --grpc_python_out=${_package_dir}
          --plugin=protoc-gen-grpc_python=${LOCUS_GRPC_PYTHON_PLUGIN} ${_proto_files}
  COMMAND ${CMAKE_COMMAND} -E touch ${_package_dir}/locus/v1/__init__.py
  DEPENDS ${_proto_files}
  COMMENT "Generating the Python stubs of locus.v1")
add_custom_target(locus_python ALL DEPENDS ${_stubs})
