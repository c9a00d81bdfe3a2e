# mvs_training: training samples rendered from synthetic scenes, the training log and its curve. No LibTorch:
# the trainer itself (trainer.cc) is part of mvs_pointmvsnet.
add_library(mvs_training training_data.cc training_log.cc depth_accuracy.cc real_scenes.cc photometric_augmentation.cc)
target_include_directories(mvs_training PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mvs_training PUBLIC mvs_synthetic mvs_view_selection mvs_evaluation mvs_colmap_formats Eigen3::Eigen
                      opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)

mvs_add_test(training_test SOURCES training_data_test.cc training_log_test.cc real_scenes_test.cc
              photometric_augmentation_test.cc LIBS mvs_training LABELS unit)
