# The Python module (docs/python.md): the package beamride (beamride/*.py) around the extension
# beamride._beamride (*.cpp here), which calls the functions the commands of studies/cli call.
# Built into build/python (PYTHONPATH=build/python python3 -c 'import beamride');
# `cmake --install build --component python --prefix VENV` installs it into a virtual environment.
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no link-time optimisation of the whole project again at every link of the module.
pybind11_add_module(_beamride NO_EXTRAS ${python_sources})
target_link_libraries(_beamride PRIVATE beamride_studies beamride_db)
set(beamride_python_dir ${CMAKE_BINARY_DIR}/python/beamride)
set_target_properties(_beamride PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${beamride_python_dir})

file(GLOB python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/beamride/*.py)
foreach(f ${python_files})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${beamride_python_dir}/${name} COPYONLY)
endforeach()

# Relative to the install prefix: a virtual environment's site-packages when the prefix is the venv.
set(BEAMRIDE_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
  CACHE STRING "Where `cmake --install --component python` puts the package beamride (relative: to the prefix)")
install(TARGETS _beamride LIBRARY DESTINATION ${BEAMRIDE_PYTHON_INSTALL_DIR}/beamride COMPONENT python)
install(FILES ${python_files} DESTINATION ${BEAMRIDE_PYTHON_INSTALL_DIR}/beamride COMPONENT python)
