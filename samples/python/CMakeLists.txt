# The `lightwarp` Python module (docs/python.md), next to its stub in <build>/python: import
# it with PYTHONPATH=<build>/python. `cmake --install` puts both into the prefix's
# LIGHTWARP_INSTALL_PYTHONDIR; the installed module finds the installed shaders from its own
# folder, so the prefix may move.
pybind11_add_module(lightwarp_python module.cpp session.cpp)
set_target_properties(lightwarp_python PROPERTIES OUTPUT_NAME lightwarp LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(lightwarp_python PRIVATE lightwarp_cli_core lightwarp_custom_node_example lightwarp_warnings)
file(RELATIVE_PATH LIGHTWARP_PYTHON_SHADERS_FROM_MODULE /prefix/${LIGHTWARP_INSTALL_PYTHONDIR} /prefix/${LIGHTWARP_INSTALL_SHADERDIR})
target_compile_definitions(lightwarp_python PRIVATE LIGHTWARP_PYTHON_SHADERS_FROM_MODULE="${LIGHTWARP_PYTHON_SHADERS_FROM_MODULE}")
configure_file(lightwarp.pyi ${PROJECT_BINARY_DIR}/python/lightwarp.pyi COPYONLY)
if(NOT LIGHTWARP_SANITIZE)
  install(TARGETS lightwarp_python LIBRARY DESTINATION ${LIGHTWARP_INSTALL_PYTHONDIR})
  install(FILES lightwarp.pyi DESTINATION ${LIGHTWARP_INSTALL_PYTHONDIR})
endif()
