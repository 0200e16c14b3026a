// A sim file that includes a module above sim: the layer check must report it, and it must not
// compile against the sim layer's include tree (tests/CMakeLists.txt).
#include <sdfcloth/scene/scene.h>
