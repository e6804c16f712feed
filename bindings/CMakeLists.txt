# nanobind extension cvs_embedded._core (built by scikit-build-core from pyproject.toml).
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

file(GLOB CVS_BIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
nanobind_add_module(_core NB_STATIC ${CVS_BIND_SOURCES})
target_link_libraries(_core PRIVATE cvs::core)
install(TARGETS _core LIBRARY DESTINATION cvs_embedded)

# Type stubs for IDEs and mypy, generated from the built module at install time.
nanobind_add_stub(_core_stub
  INSTALL_TIME
  MODULE cvs_embedded._core
  OUTPUT cvs_embedded/_core.pyi
  PYTHON_PATH ".")
