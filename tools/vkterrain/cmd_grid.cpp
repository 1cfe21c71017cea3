#include "tools/vkterrain/commands.h"

namespace vkt::cli {

void register_grid_commands(CommandGroups& groups) { (void)groups; }

}  // namespace vkt::cli
