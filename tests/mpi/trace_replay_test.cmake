# A real run recorded with --trace-messages replays on the network model: under MPI every
# receive finds its send (the replay fails otherwise), both link classes carry bytes, and
# the frames come out in the model too.
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND ${MPIEXEC} --oversubscribe --bind-to none -np 5 ${VIEWER} --triangles 60000 --size 160x120 --frames 4
                        --layout 2x2 --mode sort-both --out ${WORK_DIR}/f_%04d.exr --trace-messages ${WORK_DIR}/trace
                RESULT_VARIABLE result ERROR_VARIABLE err TIMEOUT 120)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the recorded run failed: ${err}")
endif()
foreach(rank 0 1 2 3 4)
  if(NOT EXISTS ${WORK_DIR}/trace.${rank}.jsonl)
    message(FATAL_ERROR "rank ${rank} wrote no trace")
  endif()
endforeach()
execute_process(COMMAND ${BENCH} replay ${WORK_DIR}/trace --layout 2x2 --network 2004 --json ${WORK_DIR}/replay.jsonl
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the replay failed: ${err}")
endif()
file(STRINGS ${WORK_DIR}/replay.jsonl lines)
list(GET lines -1 line)
string(JSON frames GET "${line}" frames)
string(JSON intra GET "${line}" bytes_intra_per_frame)
string(JSON inter GET "${line}" bytes_inter_per_frame)
string(JSON modelled GET "${line}" frame_ms_modelled)
if(NOT frames EQUAL 2)  # 4 frames: the first is start-up, the last has no next start
  message(FATAL_ERROR "expected 2 replayed frames, got ${frames}: ${out}")
endif()
if(NOT intra GREATER 0 OR NOT inter GREATER 0 OR NOT modelled GREATER 0)
  message(FATAL_ERROR "intra ${intra} and inter ${inter} bytes per frame, ${modelled} ms modelled: ${out}")
endif()
# Missing a rank's trace is refused with a message.
file(REMOVE ${WORK_DIR}/trace.3.jsonl)
execute_process(COMMAND ${BENCH} replay ${WORK_DIR}/trace --layout 2x2 RESULT_VARIABLE result ERROR_VARIABLE err TIMEOUT 60)
if(result EQUAL 0 OR NOT err MATCHES "trace.3.jsonl")
  message(FATAL_ERROR "a missing trace was not refused clearly (${result}): ${err}")
endif()
