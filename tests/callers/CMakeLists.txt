# Callers in other languages (client/python, client/node), each installed
# as a package into a temp environment (a venv; an npm project) and tested
# from there against a real kplan-server on a free loopback port. A test
# exits 77 (reported as skipped) when no alphabet-4 CTM table is available:
# neither in the server's default directory (KPLAN_CTM_DIR, data/ctm) nor in
# $KPLAN_SHARED_DIR/ctm.
# Their TLS cases make certificates with the openssl command at test time
# and are skipped when it is not on PATH.

set(KPLAN_CALLERS_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Python for the Python caller: the system python3, where the Debian packages python3-grpcio and python3-protobuf install")

# --- Python: the package kplan-client, installed into a temp venv ---------
# The test installs client/python with pip (its build step generates the
# kplan.v1 modules with protoc and grpc_python_plugin, the ones the C++
# build uses), then runs against the installed package.
if(TARGET protobuf::protoc)
  set(callers_protoc $<TARGET_FILE:protobuf::protoc>)
else()
  find_program(callers_protoc protoc REQUIRED)
endif()
if(TARGET gRPC::grpc_python_plugin)
  set(callers_python_plugin $<TARGET_FILE:gRPC::grpc_python_plugin>)
else()
  find_program(callers_python_plugin grpc_python_plugin REQUIRED)
endif()

add_test(NAME python_callers
  COMMAND ${KPLAN_CALLERS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python_callers_test.py
          --server=$<TARGET_FILE:kplan-server>
          --client=${KPLAN_SOURCE_DIR}/client/python
          --proto=${KPLAN_SOURCE_DIR}/proto
          --project_ctm=${KPLAN_CTM_DIR}
          --shared=${KPLAN_SHARED_DIR})
set_tests_properties(python_callers PROPERTIES
  ENVIRONMENT "PROTOC=${callers_protoc};GRPC_PYTHON_PLUGIN=${callers_python_plugin}"
  SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS callers)

# --- Node: the package kplan-client, packed and installed into a temp project
# The fixture runs `npm ci` in client/node (the dependencies and the
# devDependencies packing needs: typescript, @types/node) unless
# node_modules already matches package-lock.json (then it takes
# milliseconds). The test packs from a copy and installs the tarball.
find_program(KPLAN_NODE node)
find_program(KPLAN_NPM npm)
if(NOT KPLAN_NODE OR NOT KPLAN_NPM)
  message(WARNING "node or npm not found: the Node caller test will fail; "
          "run tools/install-deps.sh")
endif()

add_test(NAME node_callers_npm_ci
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/npm_ci.sh ${KPLAN_SOURCE_DIR}/client/node)
set_tests_properties(node_callers_npm_ci PROPERTIES
  ENVIRONMENT "NPM=${KPLAN_NPM}" FIXTURES_SETUP callers_node_modules
  TIMEOUT 600 LABELS callers)

add_test(NAME node_callers
  COMMAND ${KPLAN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/node_callers_test.js
          --server=$<TARGET_FILE:kplan-server>
          --client=${KPLAN_SOURCE_DIR}/client/node
          --proto=${KPLAN_SOURCE_DIR}/proto
          --project_ctm=${KPLAN_CTM_DIR}
          --shared=${KPLAN_SHARED_DIR})
set_tests_properties(node_callers PROPERTIES
  ENVIRONMENT "NPM=${KPLAN_NPM}" FIXTURES_REQUIRED callers_node_modules
  SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS callers)

# Sanitizer builds: the servers these tests start get the suite's options.
kplan_sanitizer_env()
