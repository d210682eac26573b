# runtime.links_without_bullet: EXE (colav_runtime_only, linked with colav_runtime alone) needs no
# Bullet library, holds no Bullet or simulator symbol, and drives the planner on LOG (a CARMEN
# log's first 300 scans), records the drive into OUT and re-plans it bit for bit.
execute_process(COMMAND ldd ${EXE} OUTPUT_VARIABLE libs RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ldd ${EXE} failed (${rc})")
endif()
if(libs MATCHES "[Bb]ullet")
  message(FATAL_ERROR "${EXE} needs a Bullet library:\n${libs}")
endif()
execute_process(COMMAND nm -C ${EXE} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "nm ${EXE} failed (${rc})")
endif()
# Bullet's classes (btDbvt, btVector3, ...) and the simulator's own.
string(REGEX MATCHALL "[^\n]*( bt[A-Z][A-Za-z0-9_]*|colav::sim::(World|SimulatedRobot|Laser|RobotModel)::)[^\n]*"
       found "${symbols}")
if(found)
  list(LENGTH found n)
  list(SUBLIST found 0 5 some)
  string(REPLACE ";" "\n" some "${some}")
  message(FATAL_ERROR "${EXE} holds ${n} Bullet or simulator symbols, such as:\n${some}")
endif()
# A symbol check that finds nothing must be able to find something: the runtime's own are there.
if(NOT symbols MATCHES "colav::sim::DriveSession::cycle")
  message(FATAL_ERROR "nm ${EXE} shows no colav::sim::DriveSession::cycle: the check sees nothing")
endif()
execute_process(COMMAND ${EXE} ${LOG} ${OUT} 300 OUTPUT_VARIABLE out ERROR_VARIABLE err
                RESULT_VARIABLE rc)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} ${LOG} ${OUT} 300 exited ${rc}")
endif()
if(NOT out MATCHES "drove 300 cycles \\(timeout, ground truth no\\); replanned 300 of 300 identical")
  message(FATAL_ERROR "not the drive expected")
endif()
