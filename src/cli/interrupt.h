// Ctrl-C (SIGINT) and SIGTERM ask a long job to stop cleanly: it finishes the
// unit of work in progress, keeps what is done and says how to resume. A
// second Ctrl-C kills the program at once.
#pragma once

namespace lookat::cli {

void install_interrupt_handler();
bool interrupt_requested();

}  // namespace lookat::cli
