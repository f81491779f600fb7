# Integration tests: the mpapic command on shipped cases, checked against references.

# Lid-driven cavity at Re 100, 128^2, against Ghia, Ghia & Shin 1982 (label: slow).
add_executable(check_cavity_centreline check_cavity_centreline.cpp)
target_link_libraries(check_cavity_centreline PRIVATE mpapic_data_formats)
add_test(NAME cavity_2d_ghia
  COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1
          sh -c "$<TARGET_FILE:mpapic> run ${PROJECT_SOURCE_DIR}/cases/cavity_2d.toml --out ${CMAKE_CURRENT_BINARY_DIR}/cavity_2d --set time.end=10 --quiet && $<TARGET_FILE:check_cavity_centreline> ${CMAKE_CURRENT_BINARY_DIR}/cavity_2d ${PROJECT_SOURCE_DIR}/tests/reference/ghia1982_re100_u.csv 0.02")
set_tests_properties(cavity_2d_ghia PROPERTIES LABELS "integration;slow" TIMEOUT 1200)

# [pair] check, report, pair (tests/integration/*_cli.sh, tests/integration/pair_ci/).
add_test(NAME check_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.sh $<TARGET_FILE:mpapic>)
add_test(NAME git_revision COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/git_revision.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
add_test(NAME report_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(report_browser PROPERTIES TIMEOUT 600 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")
# mpapic pair in 3D: the ABC flow at 16^3 against OpenFOAM, its 3D metrics and report (pictures, Q isosurfaces).
add_test(NAME pair_3d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_3d.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(pair_3d PROPERTIES LABELS integration TIMEOUT 600 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")
# mpapic converge at two tiny levels: convergence.json and its report.
add_test(NAME converge_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/converge_cli.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(converge_cli PROPERTIES TIMEOUT 600 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")
# mpapic run killed with kill -9 / SIGTERM and continued with --restart: byte-identical output.
add_test(NAME run_restart_kill COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/restart_kill.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(run_restart_kill PROPERTIES LABELS integration TIMEOUT 600)
# mpapic pair --jobs N (runs side by side, threads split) and a binary deleted mid-pair.
add_test(NAME pair_jobs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_jobs.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(pair_jobs PROPERTIES LABELS integration TIMEOUT 600 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")
# mpapic pair --executor slurm on a single-node Slurm the test starts (fails without slurm-wlm/munge).
add_test(NAME pair_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_pair.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(pair_slurm PROPERTIES LABELS integration TIMEOUT 900 RUN_SERIAL TRUE
                     ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")
# scripts/test.sh fails when CTest skipped a test (scripts/ctest_all_ran.py on a small CTest project).
add_test(NAME ctest_all_ran COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ctest_all_ran.sh ${PROJECT_SOURCE_DIR})
# mpapic report RUN_A RUN_B on batches that differ by planted multiples of their standard errors.
add_test(NAME report_against COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_against.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(report_against PROPERTIES LABELS integration TIMEOUT 600)
# No test script pipes into grep -q under pipefail (the race that failed foam_case_runs.sh).
add_test(NAME no_pipe_into_grep_q COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/no_pipe_into_grep_q.sh ${PROJECT_SOURCE_DIR})
add_test(NAME pair_batch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_batch.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
# The references say what they gate: every *_vs_nut0 gate excludes 1; a row outside the shipped case's
# published [benchmark] band, or an error against the Re 1600 DNS above 1 %, says so in its note.
add_test(NAME reference_gates COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reference_gates.py ${PROJECT_SOURCE_DIR})
# Small real cases against stored references (tests/reference/NAME.json; MPAPIC_UPDATE_REFERENCES=1
# re-centres the rows that pass, a failing row needs check --update --accept). Each uses both cores: one at a time.
# Measured on 2 shared cores: vortex_sheet_2d_ci 25-50 s; the shipped gates (below) 24 s and 99 s at load 4-5 (88 s CPU together); channel_2d_ci 15 min under load 6-10,
# 4 min at load 4 with the OpenFOAM reference reused (over the 3 min budget; ctest -LE pair_ci skips them).
# vortex_sheet_3d_ci ~100-150 s, channel_3d_ci ~115-240 s at load 11-12 (35-41 s CPU each).
foreach(name vortex_sheet_2d_ci channel_2d_ci taylor_green_3d_re1600_ci vortex_sheet_3d_ci channel_3d_ci)
  if(EXISTS ${PROJECT_SOURCE_DIR}/tests/reference/${name}.json)
    add_test(NAME pair_ci_${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_ci.sh $<TARGET_FILE:mpapic>
             ${PROJECT_SOURCE_DIR} ${name} ${PROJECT_BINARY_DIR}/tests/pair_ci)
    set_tests_properties(pair_ci_${name} PROPERTIES TIMEOUT 1500 PROCESSORS 2 RESOURCE_LOCK mpapic_cores
                         LABELS "integration;pair_ci")
  endif()
endforeach()
# Shipped case files as users run them, reduced by one rule (domain.cells halved, nothing else
# changed: tests/integration/pair_ci_shipped.sh), with a splitting variant rerun on the same
# OpenFOAM reference; gated against tests/reference/CASE_shipped_ci*.json (ensemble tolerances).
function(pair_ci_shipped case)
  if(EXISTS ${PROJECT_SOURCE_DIR}/tests/reference/${case}_shipped_ci.json)
    add_test(NAME pair_ci_${case}_shipped COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_ci_shipped.sh $<TARGET_FILE:mpapic>
             ${PROJECT_SOURCE_DIR} ${case} ${PROJECT_BINARY_DIR}/tests/pair_ci ${ARGN})
    set_tests_properties(pair_ci_${case}_shipped PROPERTIES TIMEOUT 1500 PROCESSORS 2 RESOURCE_LOCK mpapic_cores
                         LABELS "integration;pair_ci" ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")
  endif()
endfunction()
pair_ci_shipped(double_shear_layer_2d)
pair_ci_shipped(vortex_sheet_2d incremental-reflection)
# Bad case input: a message naming the key and exit status 2.
add_test(NAME run_bad_input_exits_2
  COMMAND sh -c "$<TARGET_FILE:mpapic> run ${PROJECT_SOURCE_DIR}/cases/taylor_green_2d.toml --out ${CMAKE_CURRENT_BINARY_DIR}/bad --set micropolar.nu_t=-1 --quiet 2> ${CMAKE_CURRENT_BINARY_DIR}/bad.err; test $? -eq 2 && grep -q micropolar.nu_t ${CMAKE_CURRENT_BINARY_DIR}/bad.err")
set_tests_properties(run_bad_input_exits_2 PROPERTIES LABELS integration)

# ---- mpapic foam: every shipped case, each mesh mode that applies, a few time steps ----
set(FOAM_RUN ${CMAKE_CURRENT_SOURCE_DIR}/foam_case_runs.sh)
set(FOAM_OUT ${PROJECT_BINARY_DIR}/test_scratch/integration_foam)
function(foam_case_test name case mesh forces probes)
  add_test(NAME foam_${name}
    COMMAND bash ${FOAM_RUN} $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR} ${FOAM_OUT}/${name} ${case} ${mesh} ${forces} ${probes} ${ARGN})
  set_tests_properties(foam_${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")
endfunction()
set(SHORT --set time.output_interval=0.005 --set time.end=0.01)
foam_case_test(cavity_2d_matched cavity_2d matched - - --set domain.cells=[16,16] ${SHORT} --vtk)
foam_case_test(cavity_2d_icofoam cavity_2d matched - "time,centre_ux,centre_uy,centre_p" --set domain.cells=[16,16] ${SHORT}
  --set openfoam.solver=icoFoam --set "probe=[{name=\"centre\",position=[0.5,0.5]}]")
foam_case_test(taylor_green_2d_matched taylor_green_2d matched - "time,quarter_ux,quarter_uy,quarter_p"
  --set domain.cells=[16,16] ${SHORT})
foam_case_test(taylor_green_3d_matched taylor_green_3d matched - - --set domain.cells=[8,8,8] ${SHORT})
foam_case_test(channel_2d_matched channel_2d matched "time,cylinder_fx,cylinder_fy,cylinder_cd,cylinder_cl"
  "time,wake_ux,wake_uy,wake_p" --set domain.cells=[220,41] --set time.output_interval=0.002 --set time.end=0.004)
foam_case_test(channel_2d_bodyfitted channel_2d bodyfitted "time,cylinder_fx,cylinder_fy,cylinder_cd,cylinder_cl"
  "time,wake_ux,wake_uy,wake_p" --set openfoam.obstacle_faces=32 --set time.output_interval=0.001 --set time.end=0.002)
foam_case_test(vortex_sheet_2d_matched vortex_sheet_2d matched "time,disc_fx,disc_fy,disc_cd,disc_cl"
  "time,downstream_ux,downstream_uy,downstream_p" --set domain.cells=[64,32] ${SHORT})
foam_case_test(vortex_sheet_2d_bodyfitted vortex_sheet_2d bodyfitted "time,disc_fx,disc_fy,disc_cd,disc_cl"
  "time,downstream_ux,downstream_uy,downstream_p" --set domain.cells=[64,32] ${SHORT})
# 3D body-fitted meshes (openfoam_cases/foam_mesh.md): the O-grid extruded along the
# channel_3d cylinder, and snappyHexMesh's sphere with layers turning as a rotatingWallVelocity.
foam_case_test(channel_3d_bodyfitted channel_3d bodyfitted "time,cylinder_fx,cylinder_fy,cylinder_fz,cylinder_cd,cylinder_cl"
  "time,front_ux,front_uy,front_uz,front_p,back_ux,back_uy,back_uz,back_p,front_h_ux,front_h_uy,front_h_uz,front_h_p,back_h_ux,back_h_uy,back_h_uz,back_h_p"
  --set domain.cells=[48,8,8] --set openfoam.obstacle_faces=16 --set time.output_interval=0.01 --set time.end=0.02)
foam_case_test(vortex_sheet_3d_bodyfitted vortex_sheet_3d bodyfitted "time,sphere_fx,sphere_fy,sphere_fz,sphere_cd,sphere_cl"
  "time,downstream_ux,downstream_uy,downstream_uz,downstream_p" --set domain.cells=[32,16,16] --set openfoam.obstacle_faces=32 ${SHORT})
foam_case_test(vortex_sheet_3d_matched vortex_sheet_3d matched "time,sphere_fx,sphere_fy,sphere_fz,sphere_cd,sphere_cl"
  "time,downstream_ux,downstream_uy,downstream_uz,downstream_p" --set domain.cells=[32,16,16] ${SHORT})
# OpenFOAM's MPI path: decomposePar, mpirun -np 2 ... -parallel; the case stays decomposed.
foam_case_test(vortex_sheet_2d_np2 vortex_sheet_2d matched "time,disc_fx,disc_fy,disc_cd,disc_cl"
  "time,downstream_ux,downstream_uy,downstream_p" --set domain.cells=[64,32] --np 2 ${SHORT})
# Allrun rebuilds forces.csv and probes.csv (mpapic foam --csv-only) the same as mpapic foam.
set_tests_properties(foam_vortex_sheet_2d_bodyfitted foam_vortex_sheet_2d_np2 PROPERTIES
  ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam;ALLRUN_CHECK=1")

# Bad cases are refused before OpenFOAM starts (exit 2, the key named, nothing written).
set(FOAM_REFUSED ${CMAKE_CURRENT_SOURCE_DIR}/foam_refused.sh)
function(foam_refused_test name rc text case)
  add_test(NAME foam_refused_${name}
    COMMAND bash ${FOAM_REFUSED} ${rc} ${text} $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR}/cases/${case}.toml ${FOAM_OUT}/refused_${name} ${ARGN})
endfunction()
foam_refused_test(obstacle_outside 2 obstacle[0].center channel_2d --set obstacle.0.center=[2.5,0.2])
foam_refused_test(inflow_without_profile 2 inflow cavity_2d --set domain.boundary.x_min=inflow)
foam_refused_test(periodic_one_side 2 domain.boundary taylor_green_2d --set domain.boundary.x_max=no-slip)
foam_refused_test(bodyfitted_without_disc 2 openfoam.mesh taylor_green_2d --mesh bodyfitted)
foam_refused_test(bodyfitted_3d 2 openfoam.mesh taylor_green_3d --mesh bodyfitted)
# OpenFOAM missing from PATH: a clear message and a non-zero exit.
add_test(NAME foam_refused_openfoam_missing
  COMMAND bash ${FOAM_REFUSED} 1 "OpenFOAM is missing" $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR}/cases/cavity_2d.toml ${FOAM_OUT}/refused_missing)
set_tests_properties(foam_refused_openfoam_missing PROPERTIES ENVIRONMENT "FOAM_TEST_PATH=/nonexistent")
# A run that blows up (Courant 5, no viscosity) stops with "diverged", the log's tail, exit 1.
add_test(NAME foam_diverged
  COMMAND bash ${FOAM_REFUSED} 1 "diverged" $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR}/cases/vortex_sheet_2d.toml ${FOAM_OUT}/diverged
    --mesh matched --set domain.cells=[64,32] --set time.end=1 --set time.output_interval=0.5 --set openfoam.max_courant=5 --set fluid.nu=0)
set_tests_properties(foam_diverged PROPERTIES ENVIRONMENT "FOAM_TEST_STARTED=1" TIMEOUT 300)

# [compare] mpapic compare on real OpenFOAM output (matched vs body-fitted mesh) and its
# exit status 2 on bad input.
add_test(NAME compare_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_cli.sh $<TARGET_FILE:mpapic>
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/integration_compare)
set_tests_properties(compare_cli PROPERTIES TIMEOUT 300 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")

# [interop] compare reads an OpenFOAM case as it is: decomposed on 2 ranks, ascii and binary,
# against the reconstructed case and the reconstructPar + foamToVTK path; bad case folders.
add_test(NAME foam_native_compare COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/foam_native_compare.sh $<TARGET_FILE:mpapic>
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/foam_native_compare)
set_tests_properties(foam_native_compare PROPERTIES TIMEOUT 600 PROCESSORS 2 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")

# [openfoam].time_scheme reaches fvSchemes (channel_2d is validated with Euler).
add_test(NAME foam_time_scheme_in_fvschemes
  COMMAND sh -c "rm -rf ${PROJECT_BINARY_DIR}/test_scratch/foam_ddt && $<TARGET_FILE:mpapic> foam ${PROJECT_SOURCE_DIR}/cases/channel_2d.toml --out ${PROJECT_BINARY_DIR}/test_scratch/foam_ddt --mesh matched --set domain.cells=[220,41] --no-run --quiet && grep -Eq 'default +Euler;' ${PROJECT_BINARY_DIR}/test_scratch/foam_ddt/openfoam/system/fvSchemes")
set_tests_properties(foam_time_scheme_in_fvschemes PROPERTIES ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam" TIMEOUT 120)

# [robust] Bad input, a full disk, odd --out folders and paths, deep XML: each with the exit
# status and the message it must give, nothing crashing (tests/integration/bad_input.sh).
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(bad_input PROPERTIES LABELS "integration;bad_input" TIMEOUT 600)

# scripts/force_summary.py (mpapic forces' St, c_D, lift PSD; the figure) against synthetic signals.
add_test(NAME force_summary_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/force_summary.py --self-test
         --mpapic $<TARGET_FILE:mpapic>)
set_tests_properties(force_summary_self_test PROPERTIES PASS_REGULAR_EXPRESSION "self-test passed")
# mpapic forces --json against numpy's computation of the same definitions (1e-10 relative),
# on synthetic forces.csv files and a short real channel_2d_ci run (~10 s CPU).
add_test(NAME forces_against_numpy COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/forces_against_numpy.py
         $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/forces_against_numpy)
set_tests_properties(forces_against_numpy PROPERTIES LABELS integration TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
# Exit statuses where commands meet them (a refused sbatch is 1; old splitting names: a note, or 2).
add_test(NAME exit_codes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
set_tests_properties(exit_codes PROPERTIES LABELS integration TIMEOUT 120)
