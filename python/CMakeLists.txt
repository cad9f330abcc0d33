# The reach_env package's pytest suite (python/tests) against the reach-server built here, one
# ctest per test file (label "python"; test_learning.py also "learning").
#
# Needs a Python 3 that imports grpc, google.protobuf, numpy and pytest (Debian: python3-grpcio
# python3-protobuf python3-numpy python3-pytest; scripts/install-deps.sh --python), and
# gymnasium + stable_baselines3: installed, or their source trees in ../shared/python beside
# the source tree (put on PYTHONPATH). Without them the tests are skipped with a warning.

set(REACH_PYTHON_TESTS_STATUS "skipped" CACHE INTERNAL "how the Python tests run (scripts/test.sh prints it)")
string(CONCAT _install_hint
    "apt install python3-grpcio python3-protobuf python3-numpy python3-pytest python3-torch "
    "python3-cloudpickle python3-pandas python3-matplotlib libopenblas0-pthread "
    "(scripts/install-deps.sh --python); pip install gymnasium stable-baselines3")

# Whether ${python} can run ${code} with PYTHONPATH=${pythonpath} (the tests get no other).
function(_reach_python_can python pythonpath code out)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${pythonpath}" "${python}" -c "${code}"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()
# A macro: its return() leaves this file.
macro(_reach_python_tests_skipped why)
  message(WARNING "Python tests skipped: ${why}. Install: ${_install_hint}")
  set(REACH_PYTHON_TESTS_STATUS "skipped: ${why}" CACHE INTERNAL "")
  return()
endmacro()

# The interpreter: Debian's first (its packages are the ones install-deps.sh installs), else
# python3 on PATH.
set(_base_imports "import grpc, google.protobuf, numpy, pytest")
find_program(_path_python3 NAMES python3 NO_CACHE)
set(REACH_PYTHON "")
foreach(candidate /usr/bin/python3 ${_path_python3})
  if(EXISTS "${candidate}")
    _reach_python_can("${candidate}" "" "${_base_imports}" ok)
    if(ok)
      set(REACH_PYTHON "${candidate}")
      break()
    endif()
  endif()
endforeach()
if(NOT REACH_PYTHON)
  _reach_python_tests_skipped("no python3 (/usr/bin/python3 or on PATH) can '${_base_imports}'")
endif()

# gymnasium and stable_baselines3 (which brings torch, pandas, matplotlib and cloudpickle):
# installed, else the source trees in ../shared/python.
set(_rl_imports "import gymnasium, stable_baselines3; from stable_baselines3 import SAC, HerReplayBuffer")
get_filename_component(_shared_python "${REACH_SOURCE_ROOT}/../shared/python" ABSOLUTE)
set(_pythonpath "${REACH_SOURCE_ROOT}/python")
_reach_python_can("${REACH_PYTHON}" "" "${_rl_imports}" ok)
if(ok)
  set(REACH_PYTHON_TESTS_STATUS "run with ${REACH_PYTHON} and installed gymnasium + stable_baselines3" CACHE INTERNAL "")
elseif(IS_DIRECTORY "${_shared_python}")
  _reach_python_can("${REACH_PYTHON}" "${_shared_python}" "${_rl_imports}" ok)
  if(NOT ok)
    _reach_python_tests_skipped("${REACH_PYTHON} cannot '${_rl_imports}', not even with ${_shared_python}")
  endif()
  set(_pythonpath "${_pythonpath}:${_shared_python}")
  set(REACH_PYTHON_TESTS_STATUS "run with ${REACH_PYTHON} and gymnasium + stable_baselines3 from ${_shared_python}" CACHE INTERNAL "")
else()
  _reach_python_tests_skipped("${REACH_PYTHON} cannot '${_rl_imports}' (not installed, and no ${_shared_python})")
endif()
message(STATUS "Python tests: ${REACH_PYTHON_TESTS_STATUS}")

# The gRPC stubs of reach_env (git-ignored), regenerated when the .proto or the script change.
set(_stubs "${CMAKE_CURRENT_SOURCE_DIR}/reach_env/_proto/reach_pb2.py")
add_custom_command(
  OUTPUT "${_stubs}"
  COMMAND "${REACH_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py"
  DEPENDS "${REACH_SOURCE_ROOT}/proto/reach/v1/reach.proto" "${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py"
  COMMENT "Generating python/reach_env/_proto from proto/reach/v1/reach.proto"
  VERBATIM)
add_custom_target(reach_env_stubs ALL DEPENDS "${_stubs}")

file(GLOB _test_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py")
foreach(file ${_test_files})
  get_filename_component(name "${file}" NAME_WE)
  add_test(NAME python.${name}
           COMMAND "${REACH_PYTHON}" -m pytest "python/tests/${name}.py" -q -p no:cacheprovider
           WORKING_DIRECTORY "${REACH_SOURCE_ROOT}")
  set(labels python)
  set(timeout 300)
  if(name STREQUAL "test_learning")
    list(APPEND labels learning)
    set(timeout 600)
  endif()
  set_tests_properties(python.${name} PROPERTIES
    LABELS "${labels}"
    TIMEOUT ${timeout}
    ENVIRONMENT "PYTHONPATH=${_pythonpath};REACH_SERVER_BIN=$<TARGET_FILE:reach-server>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
