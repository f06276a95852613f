# The `lightwarp` Python module (samples/python, docs/python.md): built by default when
# Debian's pybind11-dev and python3-dev are present, against Debian's own interpreter
# (/usr/bin/python3): another python3 first on PATH may lack numpy. Not in a sanitizer build
# (its runtime would have to be preloaded into the interpreter).
option(LIGHTWARP_BUILD_PYTHON "Build the Python module when pybind11 and Python's headers are found" ON)
set(LIGHTWARP_PYTHON_MODULE OFF)
if(LIGHTWARP_BUILD_PYTHON AND NOT LIGHTWARP_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(LIGHTWARP_PYTHON_MODULE ON)
    # The module links the static libraries into a shared object.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    # Where `cmake --install` puts it, relative to the prefix: the folder the interpreter
    # searches under that prefix (Debian: lib/python3.X/dist-packages, on sys.path for /usr/local).
    execute_process(
      COMMAND ${Python_EXECUTABLE} -c
              "import sysconfig,os; s=sysconfig.get_default_scheme(); s='posix_prefix' if s=='posix_local' else s; p=sysconfig.get_path('platlib', s, vars={'base':'/P','platbase':'/P'}); print(os.path.relpath(p.replace('site-packages','dist-packages') if os.path.exists('/etc/debian_version') else p, '/P'))"
      OUTPUT_VARIABLE LIGHTWARP_DEFAULT_PYTHONDIR OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
    set(LIGHTWARP_INSTALL_PYTHONDIR ${LIGHTWARP_DEFAULT_PYTHONDIR} CACHE PATH "Where the Python module is installed, under the prefix")
    message(STATUS "lightwarp: Python module for ${Python_EXECUTABLE} (${Python_VERSION}), installed to <prefix>/${LIGHTWARP_INSTALL_PYTHONDIR}")
  else()
    message(STATUS "lightwarp: no Python module (needs pybind11-dev and python3-dev: scripts/setup.sh installs them)")
  endif()
endif()
