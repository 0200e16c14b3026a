// A sim file that includes a module below sim: it must compile against the sim layer's include
// tree (tests/CMakeLists.txt), which shows the tree is there and holds the lower modules.
#include <sdfcloth/contact/contact.h>
#include <sdfcloth/sim/effect.h>
