# The fuzz targets, one per binary reader; tests/fuzz/targets/<target>_fuzzer.cc and tests/fuzz/corpus/<target>/.
set(MVS_FUZZ_TARGETS mat_file cameras_bin images_bin points3D_bin ply weights_file)
