# The Python module vtmotion (pybind11 from Debian's pybind11-dev): <build>/python/vtmotion holds the
# compiled _vtmotion module, the pure-Python package files and the shipped model, so
# PYTHONPATH=<build>/python python3 -c "import vtmotion" works; setup.py builds this same target.
# Debian's interpreter by default (its numpy, pybind11 and pytest come from apt; another python3 may come
# first on PATH, e.g. pyenv's); setup.py passes the venv's interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(VTMOTION_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/vtmotion")
pybind11_add_module(vtmotion_python MODULE src/module.cpp)
set_target_properties(vtmotion_python PROPERTIES OUTPUT_NAME _vtmotion LIBRARY_OUTPUT_DIRECTORY "${VTMOTION_PYTHON_PACKAGE_DIR}")
target_link_libraries(vtmotion_python PRIVATE vtmotion nlohmann_json::nlohmann_json)
target_compile_options(vtmotion_python PRIVATE ${VTMOTION_WARNINGS})

# The package's Python files and data next to the module, refreshed on every build.
set(VTMOTION_PYTHON_FILES
    "${CMAKE_CURRENT_SOURCE_DIR}/vtmotion/__init__.py"
    "${CMAKE_CURRENT_SOURCE_DIR}/vtmotion/__init__.pyi"
    "${CMAKE_CURRENT_SOURCE_DIR}/vtmotion/py.typed")
add_custom_command(TARGET vtmotion_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory "${VTMOTION_PYTHON_PACKAGE_DIR}/data"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${VTMOTION_PYTHON_FILES} "${VTMOTION_PYTHON_PACKAGE_DIR}"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different "${PROJECT_SOURCE_DIR}/constraints/default-model.json"
          "${PROJECT_SOURCE_DIR}/constraints/paper-model.json" "${VTMOTION_PYTHON_PACKAGE_DIR}/data"
  VERBATIM)

if(VTMOTION_BUILD_TESTS)
  # pytest on the module in the build folder: the same results as the command line on the same files.
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests")
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VTMOTION_CLI=$<TARGET_FILE:vtmotion_cli>;VTMOTION_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 300)
  # `pip install --no-build-isolation .` into a fresh venv (--system-site-packages: numpy, pybind11 from
  # Debian), reusing this build folder (VTMOTION_BUILD_DIR) so the library is not compiled twice, then the
  # quickstart's first steps in that venv.
  add_test(NAME python.pip_install
           COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/tests/pip_install.sh" "${PROJECT_SOURCE_DIR}" "${CMAKE_BINARY_DIR}")
  set_tests_properties(python.pip_install PROPERTIES TIMEOUT 600 RESOURCE_LOCK vtmotion_python_build)
  set_tests_properties(python.pytest PROPERTIES RESOURCE_LOCK vtmotion_python_build)
endif()
