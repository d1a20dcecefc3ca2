# ROS 1 message, service and action definitions the project carries (control_msgs, moveit_msgs and
# their kin are not in Debian), turned into C++ headers at build time by Debian's genmsg/gencpp,
# into the build tree: nothing generated is committed.
#
#   cellplan_ros_messages(TARGET ROOT <dir> FILES <pkg>/msg/X.msg <pkg>/action/Y.action <pkg>/srv/Z.srv ...
#                         DEPENDS <Debian message packages: std_msgs ...>)
#
# gives TARGET, an interface target whose include folder holds <pkg>/X.h for every file (an
# .action first becomes its seven messages, YAction, YGoal ... YActionFeedback, through
# actionlib_msgs' genaction). Each file's package is the first folder of its path under ROOT.
# The message checksums (md5sums) are computed by genmsg from the definitions exactly as upstream's
# are, so carrying the fields exactly as upstream defines them makes the types wire-compatible;
# tests/execution/test_ros_messages.cpp holds the generated md5sums to upstream's.

# Debian's own interpreter: genmsg and gencpp are its packages (a pyenv or venv python3 first on
# PATH would not find them).
find_program(CELLPLAN_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
find_file(CELLPLAN_GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH REQUIRED)
find_file(CELLPLAN_GENACTION genaction.py PATHS /usr/lib/actionlib_msgs NO_DEFAULT_PATH REQUIRED)
set(CELLPLAN_GENCPP_TEMPLATES /usr/share/gencpp)

function(cellplan_ros_messages target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "ROOT" "FILES;DEPENDS")
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${target})
  # The search path of every message a definition may name: the carried packages (their msg/
  # folders and the messages generated from their actions) and Debian's definitions.
  set(search)
  set(inputs)
  foreach(file IN LISTS ARG_FILES)
    string(REGEX MATCH "^[^/]+" package ${file})
    list(APPEND search ${package}:${ARG_ROOT}/${package}/msg ${package}:${out}/actions/${package})
    list(APPEND inputs ${ARG_ROOT}/${file})
  endforeach()
  foreach(dependency IN LISTS ARG_DEPENDS)
    if(NOT EXISTS /usr/share/${dependency}/msg)
      message(FATAL_ERROR "cellplan_ros_messages: /usr/share/${dependency}/msg is missing (scripts/setup.sh installs ros-${dependency})")
    endif()
    list(APPEND search ${dependency}:/usr/share/${dependency}/msg)
  endforeach()
  list(REMOVE_DUPLICATES search)
  list(TRANSFORM search PREPEND "-I")
  set(gencpp ${CELLPLAN_ROS_PYTHON} ${CELLPLAN_GENCPP} -e ${CELLPLAN_GENCPP_TEMPLATES} ${search})

  set(headers)
  foreach(file IN LISTS ARG_FILES)
    string(REGEX MATCH "^[^/]+" package ${file})
    get_filename_component(name ${file} NAME_WE)
    get_filename_component(kind ${file} LAST_EXT)
    set(include ${out}/include/${package})
    if(kind STREQUAL ".action")
      set(parts Action ActionGoal ActionResult ActionFeedback Goal Result Feedback)
      set(commands COMMAND ${CELLPLAN_ROS_PYTHON} ${CELLPLAN_GENACTION} -o ${out}/actions/${package} ${ARG_ROOT}/${file})
      set(produced)
      foreach(part IN LISTS parts)
        list(APPEND commands COMMAND ${gencpp} -p ${package} -o ${include} ${out}/actions/${package}/${name}${part}.msg)
        list(APPEND produced ${include}/${name}${part}.h)
      endforeach()
    elseif(kind STREQUAL ".srv")
      set(commands COMMAND ${gencpp} -p ${package} -o ${include} ${ARG_ROOT}/${file})
      set(produced ${include}/${name}.h ${include}/${name}Request.h ${include}/${name}Response.h)
    else()
      set(commands COMMAND ${gencpp} -p ${package} -o ${include} ${ARG_ROOT}/${file})
      set(produced ${include}/${name}.h)
    endif()
    # A message's checksum covers the messages it names: every carried file is a dependency.
    add_custom_command(OUTPUT ${produced} ${commands} DEPENDS ${inputs}
      COMMENT "gencpp: ${file}" VERBATIM)
    list(APPEND headers ${produced})
  endforeach()
  add_custom_target(${target}_headers DEPENDS ${headers})
  add_library(${target} INTERFACE)
  target_include_directories(${target} SYSTEM INTERFACE ${out}/include)
  add_dependencies(${target} ${target}_headers)
endfunction()
