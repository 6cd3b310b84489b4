sgad_add_catch_test(rollout_test SOURCES rollout_test.cc child_process_test.cc LIBS sgad_rollout sgad_messages sgad_json)
sgad_add_catch_test(slurm_test SOURCES slurm_test.cc LIBS sgad_rollout sgad_json)

# A single-node Slurm cluster in a temporary folder runs a sweep as an array job and its
# merge matches the local run bit for bit (root; skipped where Slurm cannot start).
add_test(NAME "rollout: a Slurm array sweep merges bit-identical to the local run"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties("rollout: a Slurm array sweep merges bit-identical to the local run" PROPERTIES
                     LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600)
# The batch script is printed without a running Slurm (and without sbatch).
add_test(NAME "rollout: --slurm --dry-run prints the batch scripts"
         COMMAND env PATH=/nonexistent ${PROJECT_BINARY_DIR}/bin/sgad-rollout
                 --checkpoint ${PROJECT_SOURCE_DIR}/models/pusht_strong.h5 --sampler random --episodes 5
                 --out-dir ${PROJECT_BINARY_DIR}/tests/slurm_dry_run --set resume=false
                 --set slurm.shard_episodes=2 --set slurm.partition=short --slurm --dry-run)
set_tests_properties("rollout: --slurm --dry-run prints the batch scripts" PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "#SBATCH --array=0-2\n.*#SBATCH --partition=short\n.*random_n1_h8_d0 seeds 100004-100004.*--dependency=afterok:<the array job>.*--slurm-merge")
# --print-hashes prints each configuration's label and hash and runs nothing (no LCM, no
# processes; the committed model is only hashed).
add_test(NAME "rollout: --print-hashes prints each configuration's label and hash"
         COMMAND ${PROJECT_BINARY_DIR}/bin/sgad-rollout
                 --checkpoint ${PROJECT_SOURCE_DIR}/models/pusht_strong.h5 --sampler random
                 --sampler selfgad:beta=250 --horizon 1 --episodes 5
                 --out-dir ${PROJECT_BINARY_DIR}/tests/print_hashes_nonexistent --print-hashes)
set_tests_properties("rollout: --print-hashes prints each configuration's label and hash" PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "^{\"run\":\"random_n1_h1_d0\",\"config\":\"[0-9a-f]+\"}\n{\"run\":\"selfgad_n1_b250_h1_d0\",\"config\":\"[0-9a-f]+\"}\n$")
