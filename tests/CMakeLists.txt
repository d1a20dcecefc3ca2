find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
# The tests' own: OpenCV's PNG codec (the independent check of geometry/png_io.h, and fixtures in
# formats the product never writes) and PCL's PCD reader (the reference for perception's).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
find_package(PCL 1.12 REQUIRED COMPONENTS common io)
include(GoogleTest)

# Where tests find the project's datasets, the shared reference material (which CI lays beside
# the clone as ../shared; tests that need it skip with a message when it is absent) and this
# build's programs (test_paths.h): one generated source, so that no other test object holds a path
# of this clone and ccache serves them to every clone.
configure_file(test_paths.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/test_paths.genex.cpp @ONLY)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cpp INPUT ${CMAKE_CURRENT_BINARY_DIR}/test_paths.genex.cpp)
add_library(cellplan_test_paths STATIC ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cpp)
target_include_directories(cellplan_test_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
link_libraries(cellplan_test_paths)

# A test program on the project's libraries and GoogleTest; cellplan_test also registers each of its
# tests with CTest, the others register theirs as their timing or their fixtures need.
function(cellplan_test_program name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE cellplan::execution cellplan::planning cellplan::geometry GTest::gtest GTest::gtest_main
    cellplan_warnings)
endfunction()
function(cellplan_test name)
  cellplan_test_program(${name} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

cellplan_test(test_geometry
  geometry/test_arm_ik.cpp
  geometry/test_collision_world.cpp
  geometry/test_input_files.cpp
  geometry/test_kinematics.cpp
  geometry/test_nextage_model.cpp
  geometry/test_png_io.cpp
  geometry/test_robot_loader.cpp
  geometry/test_segment_check.cpp
  geometry/test_shape.cpp
)
# OpenCV's PNG codec is the independent one the PNG module is checked against.
target_include_directories(test_geometry SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(test_geometry PRIVATE ${urdfdom_LIBRARIES} opencv_core opencv_imgcodecs)

cellplan_test(test_planning
  planning/test_bimanual.cpp
  planning/test_grasp_planner.cpp
  planning/test_manipulation_graph.cpp
  planning/test_motion_planner.cpp
  planning/test_object_model.cpp
  planning/test_placement_planner.cpp
  planning/test_reachability.cpp
  planning/test_stable_poses.cpp
  planning/test_tasks.cpp
)

cellplan_test(test_execution
  execution/test_executor.cpp
  execution/test_plan_soundness.cpp
  execution/test_pos_file.cpp
  execution/test_simulator_object.cpp
  execution/test_time_parameterization.cpp
)
# hironx-sim's object tracking is a private part of the execution library.
target_include_directories(test_execution PRIVATE ${PROJECT_SOURCE_DIR}/execution/src)

# The cell job (cell/): a task planned and executed on a hironx-sim of its own, its events and summary.
cellplan_test(test_cell cell/test_cell_job.cpp)
target_link_libraries(test_cell PRIVATE cellplan::cell)
add_dependencies(test_cell hironx-sim)

# hironx-sim as a subprocess: the tests start it themselves. The stress tests (a soak with
# misbehaving clients, the protocol fuzz campaign that scripts/fuzz.sh runs longer) on their own.
cellplan_test(test_simulator execution/test_simulator.cpp execution/test_simulator_safety.cpp)
# The stress tests hold hironx-sim to 100 ms deadlines: each alone, not beside another test on
# the machine's two cores.
cellplan_test_program(test_simulator_stress execution/test_simulator_stress.cpp)
gtest_discover_tests(test_simulator_stress DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
# The two-hand tasks over 20 seeds each, planned and run on hironx-sim: minutes, mostly waiting for
# the simulated motion, so beside other tests (hironx-sim keeps its own clock).
cellplan_test_program(test_bimanual_execution execution/test_bimanual_execution.cpp)
gtest_discover_tests(test_bimanual_execution DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1200)
foreach(sim_test test_simulator test_simulator_stress test_bimanual_execution)
  target_link_libraries(${sim_test} PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(${sim_test} hironx-sim)
endforeach()
# hironx-sim's options, each out of range: exit 2 with the reason.
function(cellplan_sim_option_test name regex)
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 "${regex}" $<TARGET_FILE:hironx-sim> ${ARGN})
endfunction()
cellplan_sim_option_test(sim_bad_port "error: --port 70000: must be in \\[0, 65535\\]" --port 70000)
cellplan_sim_option_test(sim_nan_time_scale "error: --time-scale: must be a finite number" --time-scale nan)
cellplan_sim_option_test(sim_zero_time_scale "error: --time-scale: must be a finite number" --time-scale 0)
cellplan_sim_option_test(sim_bad_idle_timeout "error: --idle-timeout" --idle-timeout -1)
cellplan_sim_option_test(sim_bad_max_clients "error: --max-clients" --max-clients 0)
cellplan_sim_option_test(sim_bad_drop_after "error: --drop-after" --drop-after -5)
cellplan_sim_option_test(sim_bad_host "error: --host 'localhost': not an IPv4 address" --host localhost)
cellplan_sim_option_test(sim_missing_scene "error: --scene /nonexistent/scene.json" --scene /nonexistent/scene.json)
cellplan_sim_option_test(sim_bad_scene "error: --scene .*bad_cell.yaml" --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_cell.yaml)
cellplan_sim_option_test(sim_ros_record "error: --record is the JSON-RPC server's: not served with --ros" --ros --record stops.jsonl)
cellplan_sim_option_test(sim_unwritable_record "error: --record /nonexistent/stops.jsonl: cannot open" --record /nonexistent/stops.jsonl)

# The dataset recorder (datasets/recorder): the Kinect v1 model, ray casting, the dataset files.
cellplan_test(test_recorder recorder/test_recorder.cpp)
target_link_libraries(test_recorder PRIVATE cellplan_recorder)

# Perception: real recordings (../shared), the default datasets, bad input, the robot self-filter.
cellplan_test(test_perception
  perception/test_bad_input.cpp
  perception/test_clusters.cpp
  perception/test_default_dataset.cpp
  perception/test_occupancy.cpp
  perception/test_outliers.cpp
  perception/test_real_data.cpp
  perception/test_robot_filter.cpp
)
# The robot filter's tests render recordings of their own and the robot's ground truth (the recorder).
target_link_libraries(test_perception PRIVATE cellplan::perception cellplan_recorder nlohmann_json::nlohmann_json opencv_core
  opencv_imgcodecs ${OCTOMAP_LIBRARIES} pcl_common pcl_filters pcl_search pcl_segmentation)
target_include_directories(test_perception SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})

# The PCD reader (perception/src/pcd_file.h) against PCL's, which only the tests link.
cellplan_test(test_pcd_file perception/test_pcd_file.cpp)
target_include_directories(test_pcd_file PRIVATE ${PROJECT_SOURCE_DIR}/perception/src)
target_include_directories(test_pcd_file SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_pcd_file PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(test_pcd_file PRIVATE cellplan::perception pcl_common pcl_io)

# The run's report (app/src/report.cpp) and its rasteriser; the page's script is the one bundled
# beside the cellplan program (console/CMakeLists.txt).
cellplan_test(test_report cli/test_report.cpp cli/test_shaded_view.cpp)
target_link_libraries(test_report PRIVATE cellplan_report nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(test_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(TARGET console_web)
  add_dependencies(test_report console_web)
endif()

foreach(bench bench_geometry bench_planning bench_execution)
  add_executable(${bench} bench/${bench}.cpp)
  target_include_directories(${bench} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${bench} PRIVATE cellplan::execution cellplan::planning cellplan::geometry benchmark::benchmark
    cellplan_warnings)
endforeach()
# Plans over seeds, each plan's executed motion replayed at 0.1 mm (scripts/replay_seeds.sh).
add_executable(replay_plans bench/replay_plans.cpp)
target_include_directories(replay_plans PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(replay_plans PRIVATE cellplan::execution cellplan::planning cellplan::geometry cellplan_warnings)
add_executable(bench_perception bench/bench_perception.cpp)
target_include_directories(bench_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_perception PRIVATE cellplan::perception benchmark::benchmark pcl_common pcl_filters pcl_segmentation
  pcl_sample_consensus cellplan_warnings)
# cellplan's start-up (`cellplan --help`, median of 20): the dynamic loader's share of every command.
# The run's report (issue 18: under 1 s), with the page's script bundled beside the cellplan program.
add_executable(bench_report bench/bench_report.cpp)
target_link_libraries(bench_report PRIVATE cellplan_report benchmark::benchmark cellplan_warnings)
if(TARGET console_web)
  add_dependencies(bench_report console_web)
endif()
add_executable(bench_startup bench/bench_startup.cpp)
target_link_libraries(bench_startup PRIVATE benchmark::benchmark cellplan_warnings)
add_dependencies(bench_startup cellplan)
add_dependencies(bench_execution hironx-sim)

# The command line as a user runs it: output and exit codes (0 done, 1 negative answer, 2 bad input).
function(cellplan_cli_test name expected_exit regex)
  # The script checks both the exit code and the output (a PASS_REGULAR_EXPRESSION alone would
  # let ctest ignore the exit code).
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh ${expected_exit} "${regex}"
    $<TARGET_FILE:cellplan> ${ARGN})
endfunction()
cellplan_cli_test(cli_robot_info 0 "17 configuration variables" robot info)
cellplan_cli_test(cli_robot_fk_initial 0 "right TCP: xyz \\[0.3256" robot fk --pose initial)
cellplan_cli_test(cli_robot_ik_solves 0 "solution\\(s\\) within joint limits" robot ik --arm left --xyz 0.3 0.2 -0.05 --rpy 180 0 180 --deg)
cellplan_cli_test(cli_robot_ik_unreachable 1 "unreachable \\(out of reach\\)" robot ik --arm right --xyz 1.5 0 0 --rpy 0 0 0)
cellplan_cli_test(cli_robot_check_folded 1 "CHEST_JOINT0_Link <-> RARM_JOINT1_Link" robot check --set rarm=1,-1,-2.7,0,0,0)
cellplan_cli_test(cli_robot_check_limits 2 "RARM_JOINT2 = 0.5.* outside" robot check --set RARM_JOINT2=0.5)
cellplan_cli_test(cli_robot_bad_urdf 2 "error: .*nonexistent.urdf" robot info --robot nonexistent.urdf)
cellplan_cli_test(cli_robot_reach 0 "right arm reaches" robot reach)
cellplan_cli_test(cli_usage_error 2 "exit=2" robot ik --xyz 1 2)
set(BOX ${PROJECT_SOURCE_DIR}/datasets/objects/box_5x5x10.obj)
cellplan_cli_test(cli_grasps_box 0 "grasps from 2 opposing face pairs" grasps ${BOX} -o ${CMAKE_CURRENT_BINARY_DIR}/grasps.json)
cellplan_cli_test(cli_grasps_millimetres 2 "give a scale of 0.001" grasps ${CMAKE_CURRENT_SOURCE_DIR}/data/box_in_millimetres.obj)
cellplan_cli_test(cli_grasps_millimetres_scaled 0 "0.050 x 0.050 x 0.100 m" grasps ${CMAKE_CURRENT_SOURCE_DIR}/data/box_in_millimetres.obj --scale 0.001)
cellplan_cli_test(cli_grasps_missing_file 2 "exit=2" grasps nonexistent.stl)
cellplan_cli_test(cli_placements_default_scene 0 "left_box: [1-9]" placements ${BOX})
cellplan_cli_test(cli_placements_target 0 "right: [1-9]" placements ${BOX} --target surface=table,x=0.30,y=-0.05 -o ${CMAKE_CURRENT_BINARY_DIR}/placements.json)
cellplan_cli_test(cli_placements_target_off_surface 1 "no placement: .*does not fit" placements ${BOX} --target surface=table,x=0.9,y=0)
cellplan_cli_test(cli_perceive_default 0 "table +height -0.200 m" perceive ${PROJECT_SOURCE_DIR}/datasets/recordings/paper_cell -o ${CMAKE_CURRENT_BINARY_DIR}/perceived_paper_cell --force)
cellplan_cli_test(cli_perceive_missing 2 "error: .*no such file or folder" perceive ${CMAKE_CURRENT_BINARY_DIR}/no_such_dataset -o ${CMAKE_CURRENT_BINARY_DIR}/never_written)
cellplan_cli_test(cli_perceive_png_without_camera 2 "needs its camera" perceive ${PROJECT_SOURCE_DIR}/datasets/recordings/paper_cell/depth/1.000000.png -o ${CMAKE_CURRENT_BINARY_DIR}/never_written)
set(TASKS ${PROJECT_SOURCE_DIR}/datasets/tasks)
cellplan_cli_test(cli_plan_task1 0 "plan: style right, 0 re-grasps" plan ${TASKS}/task1_right_cage_to_table.json -o ${CMAKE_CURRENT_BINARY_DIR}/task1.plan.json)
cellplan_cli_test(cli_plan_task2_explain 0 "holds in target placement, left hand.*path through the components.*target placement" plan ${TASKS}/task2_right_cage_to_left_box.json --explain -o ${CMAKE_CURRENT_BINARY_DIR}/task2.plan.json)
cellplan_cli_test(cli_plan_bimanual_one_arm_cannot_reach 1 "no plan: it needs both hands \\(the object's 2 kg is over one arm's payload of 1.5 kg.*where it is \\(right reaches a grasp there\\)" plan ${TASKS}/task_bimanual_one_arm_cannot_reach.json -o ${CMAKE_CURRENT_BINARY_DIR}/never_written.plan.json)
cellplan_cli_test(cli_grasps_both_heavy_box 0 "2 kg is over one arm's payload of 1.5 kg: both hands carry it.*[1-9][0-9]* pairs of grasps for both hands" grasps ${PROJECT_SOURCE_DIR}/datasets/objects/box_6x24x8.obj --mass 2 --both -o ${CMAKE_CURRENT_BINARY_DIR}/box_pairs.grasps.json)
cellplan_cli_test(cli_grasps_both_too_heavy 1 "over what both arms carry \\(3 kg\\)" grasps ${PROJECT_SOURCE_DIR}/datasets/objects/box_6x24x8.obj --mass 3.5 --both)
add_test(NAME cli_plan_same_seed_same_plan COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/same_seed_same_plan.sh
  $<TARGET_FILE:cellplan> ${TASKS}/task3_tray_to_box_upside_down.json 7)
cellplan_cli_test(cli_unknown_command 2 "unknown command 'frobnicate'; the commands are: robot.*plan" frobnicate)
cellplan_cli_test(cli_fk_deg 0 "right TCP: xyz [^]]*] m, rpy [^]]*] deg" robot fk --deg)
# Refused before the perception starts: the error is the first thing said.
cellplan_cli_test(cli_run_bad_target_before_perception 2 "^error: target 'surface=table,x=abc'" run
  --target surface=table,x=abc --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad_target)
cellplan_cli_test(cli_plan_unreachable 1 "no plan: no hand reaches the object at any of the" plan ${TASKS}/task_unreachable_target.json)
cellplan_cli_test(cli_plan_target_in_collision 1 "no plan: the target has no placement: .*collide" plan ${TASKS}/task_target_in_collision.json)
cellplan_cli_test(cli_plan_missing_task 2 "exit=2" plan ${TASKS}/no_such_task.json)
# `cellplan run`: the three paper tasks end to end on the default recordings, and its failures.
set(RECORDINGS ${PROJECT_SOURCE_DIR}/datasets/recordings)
set(MEASURED "object put down 0\\.[0-9] mm, 0\\.[0-9] deg from the planned placement, measured by hironx-sim")
set(RUN_OK "style: right, re-grasps: 0.*${MEASURED}")
cellplan_cli_test(cli_run_task1 0 "${RUN_OK}" run --out ${CMAKE_CURRENT_BINARY_DIR}/run_task1 --force --time-scale 50)
cellplan_cli_test(cli_run_task2 0 "style: (handover|place-regrasp), re-grasps: 1.*${MEASURED}" run
  --task ${TASKS}/task2_right_cage_to_left_box.json --out ${CMAKE_CURRENT_BINARY_DIR}/run_task2 --force --time-scale 50)
cellplan_cli_test(cli_run_task3 0 "style: [a-z+-]+, re-grasps: [1-9].*${MEASURED}" run
  --dataset ${RECORDINGS}/tray_cell --task ${TASKS}/task3_tray_to_box_upside_down.json --out ${CMAKE_CURRENT_BINARY_DIR}/run_task3 --force --time-scale 50)
cellplan_cli_test(cli_run_cell_config 0 "style: (handover|place-regrasp), re-grasps: 1" run --config ${PROJECT_SOURCE_DIR}/datasets/cells/paper_cell/cell.yaml
  --task ${TASKS}/task2_right_cage_to_left_box.json --out ${CMAKE_CURRENT_BINARY_DIR}/run_config --force --time-scale 50)
cellplan_cli_test(cli_run_bad_config 2 "error: .*unknown setting 'surface'" run --config ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_cell.yaml
  --out ${CMAKE_CURRENT_BINARY_DIR}/run_never)
# NEXTAGE OPEN chosen by name in cell.yaml; an unknown robot is refused with the known ones.
add_test(NAME cli_run_nextage COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/nextage_run.sh $<TARGET_FILE:cellplan> ${PROJECT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR})
cellplan_cli_test(cli_run_unknown_robot 2 "unknown_robot_cell.yaml: robot 'kuka' is not one of the known robots \\(hironx, nextage,"
  run --config ${CMAKE_CURRENT_SOURCE_DIR}/data/unknown_robot_cell.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/run_never)
cellplan_cli_test(cli_run_unknown_robot_flag 2 "robot 'kuka' is not one of the known robots \\(hironx, nextage," run --robot kuka
  --out ${CMAKE_CURRENT_BINARY_DIR}/run_never)
cellplan_cli_test(cli_bench 0 "graph planning +[0-9.]+.*all stages" bench --repeats 1)
cellplan_cli_test(cli_run_bad_dataset 2 "error: .*no such file or folder" run --dataset ${CMAKE_CURRENT_BINARY_DIR}/no_dataset
  --out ${CMAKE_CURRENT_BINARY_DIR}/run_never)
cellplan_cli_test(cli_ui_bad_datasets 2 "error: /nonexistent-datasets: the datasets folder is not a folder" ui
  --datasets /nonexistent-datasets --port 0)
cellplan_cli_test(cli_ui_dataset_out_of_folder 2 "error: dataset '\\.\\./etc': '\\.\\.' is refused" ui --dataset ../etc --port 0)
cellplan_cli_test(cli_run_target_off_surfaces 2 "error: target \\(2, 2\\) is on no perceived support surface" run
  --target surface=shelf,x=2,y=2 --out ${CMAKE_CURRENT_BINARY_DIR}/run_never)
cellplan_cli_test(cli_run_no_controller 1 "run failed: controller: .*the failed run's report: " run --controller 127.0.0.1:1
  --out ${CMAKE_CURRENT_BINARY_DIR}/run_no_controller --force)
# On real recordings (../shared, skipped when absent): a virtual robot at the table, the task's box
# moved between two free spots around the real objects; and a real object picked (--object auto)
# on every labelled frame: done with the outcome measured by hironx-sim, or a failure (exit 1) that
# says why (cli/real_object_runs.sh); one done at least (3 of the 9 at this writing).
foreach(frame learn0 learn10 learn33)
  cellplan_cli_test(cli_run_mosd_${frame} 0 "${MEASURED}" run --robot-at auto
    --dataset ${PROJECT_SOURCE_DIR}/../shared/data/kinect/mosd-learn/${frame}.pcd --out ${CMAKE_CURRENT_BINARY_DIR}/run_mosd_${frame} --force --time-scale 50)
  set_tests_properties(cli_run_mosd_${frame} PROPERTIES SKIP_REGULAR_EXPRESSION "mosd-learn/${frame}.pcd: no such file")
endforeach()
add_test(NAME cli_run_real_objects COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/real_object_runs.sh $<TARGET_FILE:cellplan>
  ${PROJECT_SOURCE_DIR}/../shared/data/kinect/mosd-learn ${CMAKE_CURRENT_BINARY_DIR}/run_real_objects)
set_tests_properties(cli_run_real_objects PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
cellplan_cli_test(cli_placements_unknown_surface 2 "no support surface 'shelf'" placements ${BOX} --target surface=shelf,x=0.3,y=0)

# `cellplan execute` on the hand-built plan, written first by a fixture test.
set(EXAMPLE_PLAN ${CMAKE_CURRENT_BINARY_DIR}/example_plan.json)
add_test(NAME write_example_plan COMMAND test_execution --gtest_filter=ExamplePlan.*)
set_tests_properties(write_example_plan PROPERTIES ENVIRONMENT CELLPLAN_EXAMPLE_PLAN=${EXAMPLE_PLAN}
  FIXTURES_SETUP example_plan)
function(cellplan_execute_test name expected_exit regex)
  cellplan_cli_test(${name} ${expected_exit} "${regex}" ${ARGN})
  set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED example_plan)
endfunction()
cellplan_execute_test(cli_execute_dry_run 0 "trajectory written.*plan done: 8 steps" execute ${EXAMPLE_PLAN} --dry-run
  --log ${CMAKE_CURRENT_BINARY_DIR}/execution.log --trajectory ${CMAKE_CURRENT_BINARY_DIR}/trajectory.json)
cellplan_execute_test(cli_execute_resume 0 "plan done: 3 steps" execute ${EXAMPLE_PLAN} --dry-run --resume-from 5)
cellplan_execute_test(cli_execute_export_pos 0 "6 .pos files" execute ${EXAMPLE_PLAN}
  --export-pos ${CMAKE_CURRENT_BINARY_DIR}/pos --force)
cellplan_execute_test(cli_execute_export_bag 0 "bag written to .*plan.bag: 8 steps.*/move_group/display_planned_path for HiroNX" execute
  ${EXAMPLE_PLAN} --export-bag ${CMAKE_CURRENT_BINARY_DIR}/plan.bag)
cellplan_execute_test(cli_execute_export_bag_no_folder 2 "--export-bag: .*does not exist" execute ${EXAMPLE_PLAN}
  --export-bag /nonexistent/folder/plan.bag)
cellplan_execute_test(cli_execute_export_bag_folder 2 "--export-bag: .*is a folder" execute ${EXAMPLE_PLAN}
  --export-bag ${CMAKE_CURRENT_BINARY_DIR})
cellplan_execute_test(cli_execute_ros_bad_name 2 "ros.actions.rarm 'rarm controller/follow' is not a ROS name" execute
  ${EXAMPLE_PLAN} --ros --config ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_ros_name_cell.yaml)
cellplan_execute_test(cli_execute_ros_unknown_group 2 "ros.actions: the robot HiroNX has no group 'rleg'" execute
  ${EXAMPLE_PLAN} --ros --config ${CMAKE_CURRENT_SOURCE_DIR}/data/unknown_ros_group_cell.yaml)
cellplan_execute_test(cli_execute_ros_unknown_setting 2 "unknown setting 'ros.action'" execute
  ${EXAMPLE_PLAN} --ros --config ${CMAKE_CURRENT_SOURCE_DIR}/data/unknown_ros_setting_cell.yaml)
cellplan_execute_test(cli_execute_ros_config_alone 2 "--config: only --ros reads" execute ${EXAMPLE_PLAN} --dry-run
  --config ${PROJECT_SOURCE_DIR}/datasets/cells/paper_cell/cell.yaml)
# The exported play.py run against a stand-in of the robot's console client: the calls in
# sequence.txt's order, and a refusal before anything moves when the robot is not at the start.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME cli_execute_export_pos_play COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/play_script.py
    ${CMAKE_CURRENT_BINARY_DIR}/pos)
  set_tests_properties(cli_execute_export_pos_play PROPERTIES DEPENDS cli_execute_export_pos FIXTURES_REQUIRED exported_pos)
  set_tests_properties(cli_execute_export_pos PROPERTIES FIXTURES_SETUP exported_pos)
endif()
cellplan_execute_test(cli_execute_export_pos_lowered 0 "note: timed slower than the caps on CHEST_JOINT0 .*RARM_JOINT0 .*6 .pos files"
  execute ${EXAMPLE_PLAN} --export-pos ${CMAKE_CURRENT_BINARY_DIR}/pos_fast --force --max-velocity 3)
cellplan_execute_test(cli_execute_bad_resume 2 "the plan has 8 steps" execute ${EXAMPLE_PLAN} --dry-run --resume-from 9)
cellplan_execute_test(cli_execute_bad_resume_text 2 "--resume-from 4x: expected a step number or auto" execute ${EXAMPLE_PLAN}
  --dry-run --resume-from 4x)
cellplan_execute_test(cli_execute_resume_auto 0 "resuming from step 0, where the robot is.*plan done: 8 steps" execute
  ${EXAMPLE_PLAN} --dry-run --resume-from auto)
# Every route to a robot checks the motion: a plan into the robot's own chest, and the example
# plan in a cell with a crate where it picks, are refused by the dry run and the .pos export.
set(SELF_COLLIDING_PLAN ${CMAKE_CURRENT_BINARY_DIR}/self_colliding_plan.json)
cellplan_execute_test(cli_execute_export_bag_refused 1 "refused: .*CHEST_JOINT0_Link collides.*nothing written" execute
  ${SELF_COLLIDING_PLAN} --export-bag ${CMAKE_CURRENT_BINARY_DIR}/never.bag)
cellplan_execute_test(cli_execute_self_collision_dry_run 1 "CHEST_JOINT0_Link collides with RARM_JOINT1_Link" execute
  ${SELF_COLLIDING_PLAN} --dry-run)
cellplan_execute_test(cli_execute_self_collision_export 1 "refused: step 0 \\(transit\\): CHEST_JOINT0_Link collides.*nothing written"
  execute ${SELF_COLLIDING_PLAN} --export-pos ${CMAKE_CURRENT_BINARY_DIR}/pos_never)
cellplan_execute_test(cli_execute_self_collision_trajectory 1 "refused: .*CHEST_JOINT0_Link collides" execute
  ${SELF_COLLIDING_PLAN} --dry-run --trajectory ${CMAKE_CURRENT_BINARY_DIR}/trajectory_never.json)
cellplan_execute_test(cli_execute_cell_collision 1 "refused: step [0-9] \\([a-z]+\\): .*crate.*nothing written" execute ${EXAMPLE_PLAN}
  --export-pos ${CMAKE_CURRENT_BINARY_DIR}/pos_never --scene ${CMAKE_CURRENT_BINARY_DIR}/crate_scene.json)
cellplan_execute_test(cli_execute_no_mode 2 "give one of --controller HOST:PORT, --ros, --dry-run or --export-pos" execute ${EXAMPLE_PLAN})
cellplan_execute_test(cli_execute_no_controller 1 "no controller at 127.0.0.1:1" execute ${EXAMPLE_PLAN} --controller 127.0.0.1:1)
cellplan_cli_test(cli_execute_bad_plan 2 "expected \"format\": \"cellplan.plan\"" execute
  ${PROJECT_SOURCE_DIR}/datasets/cells/paper_cell/scene.json --dry-run)

# The operator console's HTTP API against a running `cellplan ui`, and its page in a headless
# Chromium driven by playwright-core (both installed by scripts/setup.sh).
cellplan_test(test_console console/test_dataset_folder.cpp console/test_operator_seat.cpp)
target_include_directories(test_console PRIVATE ${PROJECT_SOURCE_DIR}/console/src)
target_link_libraries(test_console PRIVATE cellplan_console)
# Each suite shares one `cellplan ui` (its fixture starts it once, perceiving a recording), which a
# CTest test per gtest test would start again for every test: two CTest tests, the largest suite
# and all the others (a negative filter, so that a new suite cannot be left out), run side by side.
cellplan_test_program(test_console_api console/test_console_api.cpp console/test_console_robustness.cpp)
add_test(NAME ConsoleApi COMMAND test_console_api --gtest_filter=ConsoleApi.*)
add_test(NAME ConsoleApiOtherSuites COMMAND test_console_api --gtest_filter=-ConsoleApi.*)
set_tests_properties(ConsoleApi ConsoleApiOtherSuites PROPERTIES TIMEOUT 900)
target_link_libraries(test_console_api PRIVATE nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
add_dependencies(test_console_api cellplan hironx-sim)
cellplan_cli_test(cli_ui_max_body_zero 2 "max-body.*not in range" ui --max-body 0)
# The console's Stop latency under hostile connections, while a plan executes (scripts/bench.sh).
add_executable(bench_console_stop bench/bench_console_stop.cpp)
target_include_directories(bench_console_stop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_console_stop PRIVATE cellplan::execution nlohmann_json::nlohmann_json PkgConfig::HTTPLIB
  cellplan_warnings)
add_dependencies(bench_console_stop cellplan hironx-sim)
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME console_browser COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/console/web/tests/browser_test.mjs
    --cellplan $<TARGET_FILE:cellplan> --out ${CMAKE_CURRENT_BINARY_DIR}/console-screenshots)
  # 77: no Chromium on this machine (the test says so). Alone, so that the load time it prints is
  # the page's and not the other tests'.
  set_tests_properties(console_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
  add_test(NAME console_browser_help COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 0 "usage: node browser_test.mjs --cellplan"
    ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/console/web/tests/browser_test.mjs --help)
  # The run's report opened offline from file:// (console/web/tests/report_test.mjs): a `cellplan
  # run` on the default dataset first. Screenshots in tests/report-screenshots of the build folder.
  add_test(NAME report_browser COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/console/web/tests/report_test.mjs
    --cellplan $<TARGET_FILE:cellplan> --out ${CMAKE_CURRENT_BINARY_DIR}/report-screenshots)
  set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
  # A failed run's report (console/web/tests/failed_report_test.mjs): the stage, the reason, the
  # perceived cell's pictures, the graph's holds per component.
  add_test(NAME failed_report_browser COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/console/web/tests/failed_report_test.mjs
    --cellplan $<TARGET_FILE:cellplan> --out ${CMAKE_CURRENT_BINARY_DIR}/failed-report-screenshots)
  set_tests_properties(failed_report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
  add_test(NAME report_browser_help COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 0 "usage: node report_test.mjs --cellplan"
    ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/console/web/tests/report_test.mjs --help)
endif()

# The readers of user files under a bounded random fuzz campaign (CELLPLAN_FUZZ_SECONDS each,
# default 3; scripts/fuzz.sh runs longer ones), the PCD ones also against PCL's reader.
cellplan_test(test_reader_fuzz fuzz/test_reader_fuzz.cpp)
target_include_directories(test_reader_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/perception/src)
target_include_directories(test_reader_fuzz SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_reader_fuzz PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(test_reader_fuzz PRIVATE cellplan::perception cellplan_settings pcl_common pcl_io bag_fixtures)

# Bad input at every boundary (issue 13): exit 2 with the file and the problem named.
set(DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated_inputs)
file(MAKE_DIRECTORY ${GENERATED})
file(WRITE ${GENERATED}/empty.pcd "")
set(PCD_HEADER "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
file(WRITE ${GENERATED}/huge_width.pcd "${PCD_HEADER}WIDTH 4000000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4000000000\nDATA binary\n")
file(WRITE ${GENERATED}/nan_viewpoint.pcd
  "${PCD_HEADER}WIDTH 3\nHEIGHT 1\nVIEWPOINT nan 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0.1 0 1\n0 0.1 1\n0 0 1.1\n")
file(WRITE ${GENERATED}/unnormalised_viewpoint.pcd
  "${PCD_HEADER}WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 2 0 0 0\nPOINTS 3\nDATA ascii\n0.1 0 1\n0 0.1 1\n0 0 1.1\n")
string(REPEAT "[" 100000 DEEP_BRACKETS)
file(WRITE ${GENERATED}/deep.json "${DEEP_BRACKETS}")
# The robot self-filter: on by default on a posed recording, off on request; a joint_states.txt
# naming a joint the robot does not have is refused before any frame is read.
cellplan_cli_test(cli_perceive_robot_filter 0 "note: robot filter: HiroNX at the joint angles of joint_states.txt.*points: [0-9]+ read, [1-9][0-9]* on the robot removed"
  perceive ${RECORDINGS}/paper_cell -o ${GENERATED}/perceived_robot_filter --force)
cellplan_cli_test(cli_perceive_no_robot_filter 0 "note: no robot filter.*points: [0-9]+ read, 0 on the robot removed"
  perceive ${RECORDINGS}/paper_cell --no-robot-filter -o ${GENERATED}/perceived_no_robot_filter --force)
cellplan_cli_test(cli_perceive_robot_padding_nan 2 "--robot-padding: nan is not a finite number" perceive ${RECORDINGS}/paper_cell
  --robot-padding nan -o ${GENERATED}/never)
set(BAD_JOINTS ${GENERATED}/bad_joint_states)
file(MAKE_DIRECTORY ${BAD_JOINTS}/depth)
file(COPY ${RECORDINGS}/paper_cell/camera.yaml DESTINATION ${BAD_JOINTS})
file(COPY ${RECORDINGS}/paper_cell/depth/1.000000.png DESTINATION ${BAD_JOINTS}/depth)
file(WRITE ${BAD_JOINTS}/depth.txt "1.000000 depth/1.000000.png\n")
file(WRITE ${BAD_JOINTS}/joint_states.txt "timestamp NECK_JOINT\n1.000000 0\n")
cellplan_cli_test(cli_perceive_bad_joint_states 2 "error: .*joint_states.txt: joint 'NECK_JOINT' is not a joint of robot 'HiroNX'"
  perceive ${BAD_JOINTS} -o ${GENERATED}/never)
cellplan_cli_test(cli_perceive_empty_pcd 2 "error: .*empty.pcd: not a PCD file" perceive ${GENERATED}/empty.pcd -o ${GENERATED}/never)
cellplan_cli_test(cli_perceive_random_pcd 2 "error: .*random_bytes.pcd: not a PCD file" perceive ${DATA}/random_bytes.pcd -o ${GENERATED}/never)
cellplan_cli_test(cli_perceive_huge_width 2 "error: .*huge_width.pcd: WIDTH: '4000000000' is not a whole number in \\[1, 50000000\\]"
  perceive ${GENERATED}/huge_width.pcd -o ${GENERATED}/never)
cellplan_cli_test(cli_perceive_nan_viewpoint 2 "error: .*nan_viewpoint.pcd: VIEWPOINT: 'nan' is not a finite number"
  perceive ${GENERATED}/nan_viewpoint.pcd -o ${GENERATED}/never)
cellplan_cli_test(cli_perceive_unnormalised_viewpoint 2 "error: .*unnormalised_viewpoint.pcd: VIEWPOINT: the quaternion's norm is 2"
  perceive ${GENERATED}/unnormalised_viewpoint.pcd -o ${GENERATED}/never)
cellplan_cli_test(cli_perceive_huge_png 2 "error: .*huge_1e6_by_1e6.png: 1000000x1000000 pixels; a depth image has 1 to 8192 a side"
  perceive ${DATA}/huge_1e6_by_1e6.png --intrinsics 525,525,319.5,239.5 -o ${GENERATED}/never)
cellplan_cli_test(cli_perceive_nan_intrinsics 2 "--intrinsics .*'nan' is not a finite number"
  perceive ${DATA}/huge_1e6_by_1e6.png --intrinsics nan,525,319.5,239.5 -o ${GENERATED}/never)
cellplan_cli_test(cli_placements_nan_wall 2 "error: .*nan_wall/scene.json: obstacle 'cage_wall': .*nan_wall/cage_wall.obj: vertex 0 .*not finite"
  placements ${BOX} --scene ${DATA}/nan_wall/scene.json)
cellplan_cli_test(cli_plan_nan_wall 2 "error: .*nan_wall/scene.json: obstacle 'cage_wall': .*cage_wall.obj: vertex 0 .*not finite"
  plan ${DATA}/task_nan_wall.json)
add_test(NAME cli_sim_nan_wall COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2
  "error: .*nan_wall/scene.json: obstacle 'cage_wall': .*not finite" $<TARGET_FILE:hironx-sim> --port 0 --scene ${DATA}/nan_wall/scene.json)
cellplan_cli_test(cli_placements_scene_up_zero 2 "error: .*scene_up_zero.json: up \\[0 0 0\\] is not a unit vector"
  placements ${BOX} --scene ${DATA}/scene_up_zero.json)
cellplan_cli_test(cli_placements_corners_1e300 2 "error: .*scene_corners_1e300.json: support surface 'table': .*1e\\+300 is not a finite number in \\[-100, 100\\]"
  placements ${BOX} --scene ${DATA}/scene_corners_1e300.json)
cellplan_cli_test(cli_placements_deep_json 2 "error: .*deep.json: JSON nested more than 64 levels deep" placements ${BOX} --scene ${GENERATED}/deep.json)
cellplan_cli_test(cli_plan_deep_json 2 "error: .*deep.json: JSON nested more than 64 levels deep" plan ${GENERATED}/deep.json)
cellplan_cli_test(cli_plan_task_negative_mass 2 "error: .*task_negative_mass.json: object: mass \\(kg\\): -1 is not a finite number"
  plan ${DATA}/task_negative_mass.json)
cellplan_cli_test(cli_plan_task_zero_time_limit 2 "error: .*task_zero_time_limit.json: options: time_limit \\(s\\): 0 is not a finite number in \\[0.01, 3600\\]"
  plan ${DATA}/task_zero_time_limit.json)
cellplan_cli_test(cli_plan_time_limit_nan 2 "--time-limit: nan is not a finite number in \\[0.01, 3600\\]" plan ${TASKS}/task1_right_cage_to_table.json --time-limit nan)
cellplan_cli_test(cli_grasps_mass_negative 2 "--mass: -1 is not a finite number" grasps ${BOX} --mass -1)
cellplan_cli_test(cli_grasps_scale_negative 2 "--scale: -1 is not a finite number" grasps ${BOX} --scale -1)
cellplan_cli_test(cli_grasps_robot_folder 2 "error: .*/datasets: not a regular file" grasps ${BOX} --robot ${PROJECT_SOURCE_DIR}/datasets)
cellplan_cli_test(cli_run_max_velocity_nan 2 "--max-velocity: nan is not a finite number in \\[0.01, 10\\]" run --max-velocity nan)
cellplan_cli_test(cli_reach_step_nan 2 "--step: nan is not a finite number" robot reach --step nan)
cellplan_cli_test(cli_fk_set_nan 2 "--set RARM_JOINT0: 'nan' is not a finite number" robot fk --set RARM_JOINT0=nan)
cellplan_execute_test(cli_execute_max_velocity_nan 2 "--max-velocity: nan is not a finite number" execute ${EXAMPLE_PLAN} --dry-run --max-velocity nan)
add_test(NAME cli_output_folders COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/output_folders.sh $<TARGET_FILE:cellplan>
  ${PROJECT_SOURCE_DIR}/datasets ${DATA} ${CMAKE_CURRENT_BINARY_DIR}/output_folders)

# The module graph (CMake's targets) is one-way: cell below console and app (a configure of its own).
add_test(NAME module_graph COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/module_graph.sh ${PROJECT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/module_graph)

# `cellplan batch`: every job listed, a job killed mid-way fails alone, a second call reruns only
# it, bad input exit 2.
add_test(NAME cli_batch COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/batch.sh $<TARGET_FILE:cellplan>
  ${PROJECT_SOURCE_DIR}/datasets ${CMAKE_CURRENT_BINARY_DIR}/batch)
set_tests_properties(cli_batch PROPERTIES TIMEOUT 900)

# The task suite (datasets/suites/): its generator reproduces the checked-in suite (python3; skipped
# without it), every task reads and is what its "suite" block says, `cellplan task check` and
# `cellplan bench --suite` on a small suite and on bad input.
set(SUITE ${PROJECT_SOURCE_DIR}/datasets/suites/default)
add_test(NAME suite_reproduces COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/suite/suite_reproduces.sh $<TARGET_FILE:cellplan>
  ${PROJECT_SOURCE_DIR}/datasets ${CMAKE_CURRENT_BINARY_DIR}/suite_regenerated)
set_tests_properties(suite_reproduces PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
add_test(NAME suite_tasks_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/suite/suite_tasks_check.sh $<TARGET_FILE:cellplan> ${SUITE})
set_tests_properties(suite_tasks_check PROPERTIES TIMEOUT 600)
cellplan_test(test_suite_bench suite/test_suite_bench.cpp)
target_link_libraries(test_suite_bench PRIVATE cellplan_suite nlohmann_json::nlohmann_json)
add_dependencies(test_suite_bench cellplan)
cellplan_cli_test(cli_task_check_reachable 0 "reachable: start and target \\(by different arms: a change of hands\\)" task check
  ${TASKS}/task2_right_cage_to_left_box.json)
cellplan_cli_test(cli_task_check_unreachable 1 "problem: no arm reaches the object at any of the [0-9]+ target placements" task check
  ${TASKS}/task_unreachable_target.json)
cellplan_cli_test(cli_task_check_json 1 "\"reachable\": false" task check ${TASKS}/task_target_in_collision.json --json)
cellplan_cli_test(cli_task_check_not_a_task 2 "expected \"format\": \"cellplan.task\"" task check ${SUITE}/suite.json)
cellplan_cli_test(cli_bench_suite_missing 2 "error: --suite .*no_such_suite: not a folder" bench --suite ${CMAKE_CURRENT_BINARY_DIR}/no_such_suite)
cellplan_cli_test(cli_bench_suite_no_tasks_folder 2 "error: --suite .*: no tasks/ folder in it" bench --suite ${PROJECT_SOURCE_DIR}/datasets/cells)
cellplan_cli_test(cli_bench_suite_with_repeats 2 "excludes" bench --suite ${SUITE} --repeats 2)
cellplan_cli_test(cli_bench_suite_out_missing_folder 2 "does not exist" bench --suite ${SUITE} --out /nonexistent/bench.json)
cellplan_cli_test(cli_bench_jobs_without_suite 2 "requires --suite|needs --suite" bench --jobs 2)

# ROS 1 (C++17 targets, cmake/Ros1.cmake): the carried messages' md5sums against upstream's.
cellplan_test(test_ros_messages ros/test_ros_messages.cpp)
target_link_libraries(test_ros_messages PRIVATE cellplan_ros_messages)
cellplan_ros_target(test_ros_messages cellplan_ros1)
# The plan's bag export, read back with rosbag (no master).
cellplan_test(test_bag_export ros/test_bag_export.cpp)
target_link_libraries(test_bag_export PRIVATE cellplan::execution_ros cellplan_ros_messages cellplan_rosbag)
cellplan_ros_target(test_bag_export cellplan_ros1)
# End to end through ROS: its own master, hironx-sim --ros and `cellplan execute --ros` (stop
# within 100 ms, resume, a fault): alone, as the simulator's stress tests, for its timing.
cellplan_test_program(test_ros_execution ros/test_ros_execution.cpp)
target_link_libraries(test_ros_execution PRIVATE cellplan_ros_messages)
cellplan_ros_target(test_ros_execution cellplan_ros1)
add_dependencies(test_ros_execution cellplan hironx-sim)
gtest_discover_tests(test_ros_execution DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# perception's bag reader (its ROS module loaded on first use) against bags written by the
# recorder and by fixtures (C++17: ROS 1's headers) with the faults a real bag may have.
add_library(bag_fixtures STATIC perception/bag_fixtures.cpp)
target_include_directories(bag_fixtures PRIVATE ${PROJECT_SOURCE_DIR}/datasets/recorder/src)
target_link_libraries(bag_fixtures PUBLIC Eigen3::Eigen PRIVATE cellplan_recorder_bag)
cellplan_ros_target(bag_fixtures cellplan_rosbag)
target_link_libraries(bag_fixtures PRIVATE cellplan_ros1)
cellplan_test(test_message_layout perception/test_message_layout.cpp ${PROJECT_SOURCE_DIR}/perception/bag/message_layout.cpp)
target_include_directories(test_message_layout PRIVATE ${PROJECT_SOURCE_DIR}/perception)
cellplan_ros_target(test_message_layout cellplan_ros1)
cellplan_test(test_bag_dataset perception/test_bag_dataset.cpp)
target_link_libraries(test_bag_dataset PRIVATE cellplan::perception cellplan_recorder bag_fixtures)
# `cellplan perceive REC.bag`: the default recording as a bag, and bags that are not (exit 2).
set(TEST_BAGS ${CMAKE_CURRENT_BINARY_DIR}/bags)
add_test(NAME cli_make_test_bags COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/make_test_bags.sh $<TARGET_FILE:cellplan-record>
  ${PROJECT_SOURCE_DIR}/datasets/recordings/paper_cell ${TEST_BAGS})
set_tests_properties(cli_make_test_bags PROPERTIES FIXTURES_SETUP test_bags)
cellplan_cli_test(cli_perceive_bag 0 "ROS bag, 10 frames, camera poses in WAIST.*robot filter: .*paper_cell.bag.*support surfaces"
  perceive ${TEST_BAGS}/paper_cell.bag -o ${TEST_BAGS}/perceived --force)
cellplan_cli_test(cli_perceive_truncated_bag 2 "error: .*truncated.bag: .*truncated" perceive ${TEST_BAGS}/truncated.bag -o ${TEST_BAGS}/out)
cellplan_cli_test(cli_perceive_noise_bag 2 "error: .*noise.bag: not a ROS bag" perceive ${TEST_BAGS}/noise.bag -o ${TEST_BAGS}/out)
cellplan_cli_test(cli_perceive_bag_topic 2 "error: .*--depth-topic /nothing: not a sensor_msgs/Image topic of the bag \\(its image topics: /camera/depth/image_raw\\)"
  perceive ${TEST_BAGS}/paper_cell.bag --depth-topic /nothing -o ${TEST_BAGS}/out)
set_tests_properties(cli_perceive_bag cli_perceive_truncated_bag cli_perceive_noise_bag cli_perceive_bag_topic PROPERTIES FIXTURES_REQUIRED test_bags)
add_test(NAME cli_record_bag_name COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 "error: .*out.txt: a bag's name ends in .bag"
  $<TARGET_FILE:cellplan-record> --from ${PROJECT_SOURCE_DIR}/datasets/recordings/paper_cell --bag ${TEST_BAGS}/out.txt)

# The modules a program loads at run time (geometry/module_loader.h) are built before any test
# program, so that a test or benchmark never runs against a stale or missing one.
get_property(test_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
foreach(target IN LISTS test_targets)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    add_dependencies(${target} cellplan_perception_module cellplan_ros_module cellplan_bag_module)
  endif()
endforeach()
