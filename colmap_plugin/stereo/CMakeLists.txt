# SPDX-License-Identifier: BSD-3-Clause
# mvs_stereo: what `patch_match_stereo` (and `dense`, `batch`) runs, as a library: the plan of every view, shards,
# locks and resume (stereo_runner), the run's options (stereo_options), the per-view stages from the method's estimate to the written maps
# (stereo_view_maps), the record of what made each view's maps (stereo_map_record), the memory check before any work
# (stereo_memory), the finish of the workspace (stereo_finish) and the filter and fusion of a workspace's maps
# (workspace_fusion: geometric_filter, fusion). The commands parse options and call RunStereo.
add_library(mvs_stereo stereo_options.cc stereo_runner.cc stereo_view_maps.cc stereo_finish.cc stereo_memory.cc stereo_map_record.cc
            dense_scene.cc import_depth_maps.cc workspace_fusion.cc
            shipped_files.cc)
target_include_directories(mvs_stereo PUBLIC ${PROJECT_SOURCE_DIR})
# Only shipped_files.cc turns this into paths; every default is resolved at run time (installed or source tree).
set_source_files_properties(shipped_files.cc PROPERTIES COMPILE_DEFINITIONS MVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mvs_stereo PUBLIC mvs_colmap_formats mvs_view_selection mvs_fusion_bridge mvs_depth_methods_whole
                      mvs_pointmvsnet mvs_training_runs opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)

mvs_add_test(stereo_test SOURCES stereo_memory_test.cc LIBS mvs_stereo LABELS unit)
