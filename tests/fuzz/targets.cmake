# The fuzz targets (tests/fuzz/fuzz_<name>.cpp), for the libFuzzer build and the replays in ctest.
set(SORTBOTH_FUZZ_TARGETS gltf molecule camera_path calibration wire live_messages)
