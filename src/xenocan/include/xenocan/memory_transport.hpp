// The in-process memory:// bus (for tests and simulations in one process).
#pragma once

#include <string>

#include "xenocan/transport.hpp"

namespace xenocan {

// Takes the memory bus NAME down (senders fail, readers get one error, reopen
// fails) or brings it back up: a bus loss without hardware.
void set_memory_bus_down(const std::string& name, bool down);

}  // namespace xenocan
