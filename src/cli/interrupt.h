// Ctrl-C (SIGINT), SIGTERM and SIGUSR1 (a Slurm job's warning before its time
// limit or a preemption) ask a long job to stop cleanly: it finishes the unit
// of work in progress, keeps what is done and says how to resume. A second
// request more than a second after the first kills the program at once; one
// within that second is the same request arriving twice (from the terminal
// and a parent, or from Slurm to every process of a step).
#pragma once

namespace lookat::cli {

void install_interrupt_handler();
bool interrupt_requested();
/// The signal of the first request (0: none).
int interrupt_signal();

}  // namespace lookat::cli
