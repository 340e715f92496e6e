// A test seam, set by the tests only: LOOKAT_TEST_KILL_AT=PHASE:N makes the program kill itself with
// SIGKILL (as a crash, a power cut or the OOM killer would) the N-th time it
// passes the named point, so kill-and-resume tests stop a job at a chosen
// phase instead of after a random delay. Unset, it costs one check.
//
// Phases: collect-episode (an episode's part file written), train-step (a
// gradient step taken, mid-epoch), eval-rollout (a rollout's row written),
// study-stage (a stage finished).
#pragma once

namespace lookat::base::test_seam {

/// \brief Kills the process here when a test asked for it (LOOKAT_TEST_KILL_AT).
void kill_point(const char* phase);

}  // namespace lookat::base::test_seam
