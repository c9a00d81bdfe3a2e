# SPDX-License-Identifier: BSD-3-Clause
# mvs_training: training samples rendered from synthetic scenes, the training log and its curve. No LibTorch:
# the trainer itself (trainer.cc) is part of mvs_pointmvsnet.
add_library(mvs_training training_data.cc training_log.cc depth_accuracy.cc real_scenes.cc photometric_augmentation.cc
            workspace_samples.cc)
target_include_directories(mvs_training PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_training PUBLIC mvs_synthetic mvs_view_selection mvs_evaluation mvs_colmap_formats Eigen3::Eigen
                      opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)

mvs_add_test(training_test SOURCES training_data_test.cc training_log_test.cc real_scenes_test.cc
              photometric_augmentation_test.cc workspace_samples_test.cc LIBS mvs_training mvs_fusion_bridge_testing
              LABELS unit)

# mvs_training_runs: the runs that the train and evaluate_network commands drive (training_run.h,
# network_evaluation.h): data sources, validation, checkpoints and logs; the per-iteration tables of the network
# against the plane sweep. Uses the network through its torch-free interfaces (depth_estimator.h, trainer.h), so
# it compiles without torch headers. The methods are linked whole, as everywhere (methods/CMakeLists.txt).
add_library(mvs_training_runs training_run.cc training_run_options.cc network_evaluation.cc evaluation_pictures.cc
            tum_source_registration.cc statistics_adaptation.cc
            sample_scaling.cc)
target_include_directories(mvs_training_runs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_training_runs PUBLIC mvs_training mvs_pointmvsnet mvs_depth_methods_whole mvs_fusion_bridge
                      mvs_evaluation mvs_colmap_formats opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)

mvs_add_test(training_runs_test SOURCES training_run_test.cc network_evaluation_test.cc statistics_adaptation_test.cc
             sample_scaling_test.cc
             LIBS mvs_training_runs mvs_fusion_bridge_testing LABELS unit)
