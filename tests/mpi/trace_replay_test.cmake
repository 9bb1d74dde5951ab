# A real run recorded with --trace-messages replays on the network model: under MPI every
# receive finds its send (the replay fails otherwise), both link classes carry bytes, and
# the frames come out in the model too.
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${WORK_DIR}")
# Frames in flight (depth 2): rank 0 collects a frame after starting the next one.
foreach(depth 1 2)
  set(trace ${WORK_DIR}/depth${depth})
  execute_process(COMMAND ${MPIEXEC} --oversubscribe --bind-to none -np 5 ${VIEWER} --triangles 60000 --size 160x120 --frames 4
                          --layout 2x2 --mode sort-both --pipeline-depth ${depth} --out ${WORK_DIR}/f_%04d.exr --trace-messages ${trace}
                  RESULT_VARIABLE result ERROR_VARIABLE err TIMEOUT 120)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "the recorded run (depth ${depth}) failed: ${err}")
  endif()
  foreach(rank 0 1 2 3 4)
    if(NOT EXISTS ${trace}.${rank}.jsonl)
      message(FATAL_ERROR "rank ${rank} wrote no trace (depth ${depth})")
    endif()
  endforeach()
  execute_process(COMMAND ${BENCH} replay ${trace} --layout 2x2 --network 2004 --json ${trace}.replay.jsonl
                  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "the replay (depth ${depth}) failed: ${err}")
  endif()
  file(STRINGS ${trace}.replay.jsonl lines)
  list(GET lines -1 line)
  foreach(key frames bytes_intra_per_frame bytes_inter_per_frame frame_ms_modelled frame_ms_measured server_ms_modelled server_ms_measured)
    string(JSON ${key} GET "${line}" ${key})
    if(NOT ${key} GREATER 0)
      message(FATAL_ERROR "depth ${depth}: ${key} is ${${key}}: ${out}")
    endif()
  endforeach()
  if(NOT frames EQUAL 2)  # 4 frames: the first is start-up, the last has no next start
    message(FATAL_ERROR "depth ${depth}: expected 2 replayed frames, got ${frames}: ${out}")
  endif()
  if(out MATCHES " -[0-9.]+ ")
    message(FATAL_ERROR "depth ${depth}: a negative time: ${out}")
  endif()
endforeach()
set(trace ${WORK_DIR}/depth1)
# Missing a rank's trace is refused with a message.
file(REMOVE ${trace}.3.jsonl)
execute_process(COMMAND ${BENCH} replay ${trace} --layout 2x2 RESULT_VARIABLE result ERROR_VARIABLE err TIMEOUT 60)
if(result EQUAL 0 OR NOT err MATCHES "depth1.3.jsonl")
  message(FATAL_ERROR "a missing trace was not refused clearly (${result}): ${err}")
endif()
# A trace prefix that cannot be written fails on every rank before any frame, naming it.
execute_process(COMMAND ${MPIEXEC} --oversubscribe --bind-to none -np 3 ${VIEWER} --triangles 20000 --size 160x120 --frames 2
                        --layout 1x2 --out ${WORK_DIR}/bad_%04d.exr --trace-messages /proc/sortboth-no-such/trace
                RESULT_VARIABLE result ERROR_VARIABLE err TIMEOUT 60)
if(result EQUAL 0 OR NOT err MATCHES "cannot make the folder /proc/sortboth-no-such" OR EXISTS ${WORK_DIR}/bad_0000.exr)
  message(FATAL_ERROR "an unwritable trace prefix was not refused up front (${result}): ${err}")
endif()
