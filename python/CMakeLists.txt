# The Python module (docs/python.md): build/python/cfverify is an importable package (add
# build/python to PYTHONPATH). Debian's pybind11 and Python 3; not in the sanitizer builds (a
# module under ASan needs the runtime preloaded into the interpreter).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter: the one the apt packages (NumPy, pytest) are installed for.
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(package_dir ${PROJECT_BINARY_DIR}/python/cfverify)
pybind11_add_module(cfverify_python MODULE NO_EXTRAS cfverify_module.cc)
set_target_properties(cfverify_python PROPERTIES OUTPUT_NAME _cfverify
                                                 LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(cfverify_python PRIVATE cfverify::plan cfverify::verify cfverify::scenario
                                              cfverify::generation cfverify::robot
                                              cfverify::contact)
foreach(file __init__.py sweep.py)
  configure_file(cfverify/${file} ${package_dir}/${file} COPYONLY)
endforeach()

if(CFVERIFY_BUILD_TESTS)
  add_test(NAME python_test
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_test PROPERTIES
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;CFVERIFY_BIN=$<TARGET_FILE:cfverify>;CFVERIFY_DATA=${CFVERIFY_DATA_DIR}"
    TIMEOUT 600)
endif()
