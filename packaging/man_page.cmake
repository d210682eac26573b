# Installs the manual page of one program, made by help2man from the built program's --help and
# --version, so the page and --help never disagree. Called at install time (install(CODE)) with
#   COLAV_MAN_HELP2MAN  help2man
#   COLAV_MAN_PROGRAM   the built program
#   COLAV_MAN_NAME      its installed name
#   COLAV_MAN_SUMMARY   the line of the page's NAME section
#   COLAV_MAN_SUBCOMMANDS  subcommands whose --help goes in a SUBCOMMANDS section (may be empty)
#   COLAV_MAN_DIR, COLAV_MAN_DATA  the man and data folders, relative to the install prefix
#   COLAV_MAN_WORK      a folder of the build tree for help2man's input
# The examples in --help name files of share/colav/; COLAV_DATA_DIR makes them the installed paths.
set(prefix "${CMAKE_INSTALL_PREFIX}")
set(page_dir "$ENV{DESTDIR}${prefix}/${COLAV_MAN_DIR}/man1")
set(page "${page_dir}/${COLAV_MAN_NAME}.1")
file(MAKE_DIRECTORY "${page_dir}")
# The studio starts Qt offscreen, which wants a private runtime folder.
set(runtime_dir "${COLAV_MAN_WORK}/man-xdg-runtime")
file(MAKE_DIRECTORY "${runtime_dir}")
file(CHMOD "${runtime_dir}" PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
set(run_env QT_QPA_PLATFORM=offscreen "XDG_RUNTIME_DIR=${runtime_dir}"
            "COLAV_DATA_DIR=${prefix}/${COLAV_MAN_DATA}/colav")

# help2man reads an include file of [SECTION] blocks of roff: each subcommand's --help, verbatim.
set(include_option "")
if(COLAV_MAN_SUBCOMMANDS)
  set(include_file "${COLAV_MAN_WORK}/${COLAV_MAN_NAME}.h2m")
  set(include_option "--include=${include_file}")
  file(WRITE "${include_file}" "[SUBCOMMANDS]\n")
  foreach(sub IN LISTS COLAV_MAN_SUBCOMMANDS)
    execute_process(COMMAND ${CMAKE_COMMAND} -E env ${run_env} "${COLAV_MAN_PROGRAM}" ${sub} --help
                    OUTPUT_VARIABLE text RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "${COLAV_MAN_NAME} ${sub} --help exited ${rc}")
    endif()
    string(REPLACE "\\" "\\e" text "${text}")
    string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
    file(APPEND "${include_file}" ".SS \"${COLAV_MAN_NAME} ${sub}\"\n.nf\n${text}.fi\n")
  endforeach()
endif()

execute_process(
  COMMAND ${CMAKE_COMMAND} -E env ${run_env} "${COLAV_MAN_HELP2MAN}" --no-info
          "--name=${COLAV_MAN_SUMMARY}" ${include_option}
          "--output=${page}" "${COLAV_MAN_PROGRAM}"
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "help2man could not make ${page} from ${COLAV_MAN_PROGRAM}: ${err}")
endif()
# help2man names the program by the path it ran; the page is the installed one's.
file(READ "${page}" roff)
string(REPLACE "${COLAV_MAN_PROGRAM}" "${COLAV_MAN_NAME}" roff "${roff}")
file(WRITE "${page}" "${roff}")
execute_process(COMMAND gzip -n -9 -f "${page}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "gzip ${page} failed")
endif()
message(STATUS "Installing: ${page}.gz (help2man)")
