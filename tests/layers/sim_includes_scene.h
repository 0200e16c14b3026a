// A sim file that includes a module above sim: the layer check must report it (tests/CMakeLists.txt).
#include <sdfcloth/scene/scene.h>
