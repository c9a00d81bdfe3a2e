# SPDX-License-Identifier: BSD-3-Clause
# The fuzz targets, one per reader of a binary or text file; tests/fuzz/targets/<target>_fuzzer.cc and tests/fuzz/corpus/<target>/.
set(MVS_FUZZ_TARGETS mat_file cameras_bin images_bin points3D_bin cameras_txt images_txt points3D_txt ply weights_file
    patch_match_cfg map_record project_file)
