#include "tools/vkterrain/commands.h"

namespace vkt::cli {

void register_classify_commands(CommandGroups& groups) { (void)groups; }

}  // namespace vkt::cli
