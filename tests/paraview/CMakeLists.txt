# ParaView check of the snapshot output: write_sample writes a two-snapshot series with
# parallel HDF5 (2 ranks), then check_xdmf.py opens series.xmf and walls.xmf with pvpython.
# Label: paraview.
add_executable(write_sample write_sample.cpp)
target_link_libraries(write_sample PRIVATE hybridsph_core hybridsph_warnings)

set(PARAVIEW_SAMPLE_DIR ${CMAKE_CURRENT_BINARY_DIR}/sample)
set(PARAVIEW_SAMPLE_FLUID 50)
set(PARAVIEW_SAMPLE_WALL 20)

add_test(NAME paraview_write_sample
         COMMAND ${HYBRIDSPH_MPIEXEC} -n 2 $<TARGET_FILE:write_sample> ${PARAVIEW_SAMPLE_DIR}
                 ${PARAVIEW_SAMPLE_FLUID} ${PARAVIEW_SAMPLE_WALL})
set_tests_properties(paraview_write_sample PROPERTIES
  LABELS paraview ENVIRONMENT "${HYBRIDSPH_MPI_ENV}" PROCESSORS 2 TIMEOUT 120
  FIXTURES_SETUP paraview_sample)

find_program(PVPYTHON pvpython)
if(PVPYTHON)
  # Headless: reading needs no display and no special environment (checked with ParaView 5.11
  # from Debian with no X server). Rendering would: this build has no EGL/OSMesa, so even
  # --force-offscreen-rendering crashes in XSync without one, which is why the check never renders.
  add_test(NAME paraview_open_series
           COMMAND ${PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py ${PARAVIEW_SAMPLE_DIR}
                   ${PARAVIEW_SAMPLE_FLUID} --walls ${PARAVIEW_SAMPLE_WALL} --steps 2
                   --last-time 0.5 --fluid-arrays velocity,density,pressure,id,rank
                   --wall-arrays normal,id,rank)
  set_tests_properties(paraview_open_series PROPERTIES ENVIRONMENT "${HYBRIDSPH_MPI_ENV}")
else()
  # Never skip silently: the test still exists, and fails saying what is missing.
  message(WARNING "pvpython not found: the paraview tests will fail; install python3-paraview")
  add_test(NAME paraview_open_series
           COMMAND ${CMAKE_COMMAND} -E echo
                   "FAILED: pvpython not found; install python3-paraview and re-run cmake")
  set_tests_properties(paraview_open_series PROPERTIES FAIL_REGULAR_EXPRESSION "FAILED")
endif()
set_tests_properties(paraview_open_series PROPERTIES
  LABELS paraview TIMEOUT 300 FIXTURES_REQUIRED paraview_sample)

# The same check on a real run of the solver on 2 ranks (counts derived in the case file).
set(PARAVIEW_RUN_DIR ${CMAKE_CURRENT_BINARY_DIR}/tiny_dam_break)
add_test(NAME paraview_solver_run
         COMMAND ${HYBRIDSPH_MPIEXEC} -n 2 $<TARGET_FILE:hybridsph>
                 ${CMAKE_CURRENT_SOURCE_DIR}/tiny_dam_break.yaml --output ${PARAVIEW_RUN_DIR} --quiet --overwrite)
set_tests_properties(paraview_solver_run PROPERTIES
  LABELS paraview ENVIRONMENT "${HYBRIDSPH_MPI_ENV}" PROCESSORS 2 TIMEOUT 120
  FIXTURES_SETUP paraview_solver)
if(PVPYTHON)
  add_test(NAME paraview_open_solver_run
           COMMAND ${PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py ${PARAVIEW_RUN_DIR} 48
                   --walls 150 --steps 3 --last-time 0.02
                   --fluid-arrays velocity,density,pressure,id,rank --wall-arrays id,rank)
else()
  add_test(NAME paraview_open_solver_run
           COMMAND ${CMAKE_COMMAND} -E echo
                   "FAILED: pvpython not found; install python3-paraview and re-run cmake")
  set_tests_properties(paraview_open_solver_run PROPERTIES FAIL_REGULAR_EXPRESSION "FAILED")
endif()
set_tests_properties(paraview_open_solver_run PROPERTIES
  LABELS paraview TIMEOUT 300 FIXTURES_REQUIRED paraview_solver)

# The README's headless recipe on the same run: scripts/render_views.sh (pvpython under
# xvfb-run -noreset: pvpython 5.11 needs an X server to render, even off screen, and segfaults
# at the first render without one) draws the standard views to PNG, and check_png.py looks at
# what came out. DISPLAY is unset so that the test takes the headless path wherever it runs.
find_program(XVFB_RUN xvfb-run)
set(PARAVIEW_VIEWS_DIR ${CMAKE_CURRENT_BINARY_DIR}/tiny_dam_break_views)
if(PVPYTHON AND XVFB_RUN)
  add_test(NAME paraview_render_views
           COMMAND sh -c "rm -rf \"$3\" && env -u DISPLAY bash \"$2/scripts/render_views.sh\" \"$4\" --out \"$3\" && \"$1\" \"$5\" \"$3\" velocity.png pressure.png"
                   sh ${PVPYTHON} ${PROJECT_SOURCE_DIR} ${PARAVIEW_VIEWS_DIR} ${PARAVIEW_RUN_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/check_png.py)
else()
  add_test(NAME paraview_render_views
           COMMAND ${CMAKE_COMMAND} -E echo
                   "FAILED: pvpython or xvfb-run not found; run scripts/install_deps.sh --with-paraview and re-run cmake")
  set_tests_properties(paraview_render_views PROPERTIES FAIL_REGULAR_EXPRESSION "FAILED")
endif()
set_tests_properties(paraview_render_views PROPERTIES
  LABELS paraview TIMEOUT 300 FIXTURES_REQUIRED paraview_solver)
