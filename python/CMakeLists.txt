# packwave._core (pybind11) and the pure-Python package around it, laid out as
# build/python/packwave/ so that PYTHONPATH=build/python imports it; under
# scikit-build-core (pip install .) the same targets are installed into the wheel.
pybind11_add_module(_core MODULE NO_EXTRAS src/module.cpp)  # no LTO: the static libraries are not built for it
target_link_libraries(_core PRIVATE packwave::packwave)
target_compile_definitions(_core PRIVATE PACKWAVE_VERSION="${PROJECT_VERSION}")
# The bindings convert arguments and results; the work they call is the
# library's, built at -O3. At -O1 the module compiles in 80 % of the time
# (docs/performance.md, "The tests' unity builds").
target_compile_options(_core PRIVATE -O1)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/packwave)

set(PACKWAVE_PY_FILES packwave/__init__.py packwave/_arguments.py packwave/configuration.py packwave/packing.py
                      packwave/mechanics.py packwave/acoustics.py packwave/capillary.py packwave/studies.py
                      packwave/_table.py
                      packwave/_core.pyi packwave/py.typed)
foreach(f ${PACKWAVE_PY_FILES})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

if(DEFINED SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION packwave)
  install(TARGETS packwave RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})  # the CLI beside the module
endif()

# pytest through CTest (label python): the package against the CLI; and the
# tutorial (labels python, slow), its figure into the build tree.
if(PACKWAVE_BUILD_TESTS)
  set(PACKWAVE_PY_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "PACKWAVE_CLI=$<TARGET_FILE:packwave>"
                      "PACKWAVE_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data" "MPLBACKEND=Agg")
  add_test(NAME python_package COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                       ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_package PROPERTIES LABELS python ENVIRONMENT "${PACKWAVE_PY_ENV}")
  # The tutorial's whole path at 200 grains (its default, 500, is the
  # reader's: 10 s against 3 s here, the same calls).
  add_test(NAME python_tutorial
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/tutorial.py
                   --output ${PROJECT_BINARY_DIR}/python_tutorial --grains 200)
  set_tests_properties(python_tutorial PROPERTIES LABELS "python;slow" ENVIRONMENT "${PACKWAVE_PY_ENV}")
endif()
