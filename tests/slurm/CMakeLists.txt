# SPDX-License-Identifier: BSD-3-Clause
# The sharded stereo on a real Slurm cluster: a CTest fixture starts munged, slurmctld and slurmd on localhost
# (start_local_slurm.sh, its folder in the build tree), slurm_array_test runs the scripts/slurm templates on
# it against a one-process run, and the cleanup stops the cluster whatever the test did. Label "slurm"
# (`ctest -L slurm`; `ctest -LE slurm` leaves it out). Needs slurm-wlm and munge
# (scripts/install_dependencies.sh); about 2-3 minutes on 2 cores.
set(MVS_SLURM_CLUSTER_DIR ${CMAKE_CURRENT_BINARY_DIR}/cluster)

add_test(NAME slurm_cluster_start
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/start_local_slurm.sh ${MVS_SLURM_CLUSTER_DIR})
add_test(NAME slurm_cluster_stop
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stop_local_slurm.sh ${MVS_SLURM_CLUSTER_DIR})
add_test(NAME slurm_array_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_array_test.sh $<TARGET_FILE:colmap_pointmvsnet>
          $<TARGET_FILE:colmap_pointmvsnet_research>)

set_tests_properties(slurm_cluster_start PROPERTIES FIXTURES_SETUP slurm_cluster LABELS slurm TIMEOUT 120)
set_tests_properties(slurm_cluster_stop PROPERTIES FIXTURES_CLEANUP slurm_cluster LABELS slurm TIMEOUT 120)
# Two 1-CPU array tasks side by side take both cores of a 2-core machine: PROCESSORS 2 keeps `ctest -j2` from
# running another test beside it.
set_tests_properties(slurm_array_test PROPERTIES
  FIXTURES_REQUIRED slurm_cluster
  LABELS slurm
  PROCESSORS 2
  TIMEOUT 900
  ENVIRONMENT "MVS_SLURM_DIR=${MVS_SLURM_CLUSTER_DIR};QT_QPA_PLATFORM=offscreen")
