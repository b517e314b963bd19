# The cluster workflow end to end (label cluster, in the default run): darkroom-submit on a
# one-node Slurm cluster of the test's own, GNU parallel, checkpoints under SIGKILL, partitions.
darkroom_add_gtest(cluster_test LABELS cluster
  SOURCES cluster_test.cpp cluster_test_util.cpp submit_plan_test.cpp
  LIBS darkroom_submit)
add_dependencies(cluster_test darkroom-submit render exrmerge)
