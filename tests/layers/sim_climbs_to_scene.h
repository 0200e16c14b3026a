// A sim file whose relative include climbs into scene: the layer check must report it
// (tests/CMakeLists.txt); an include tree cannot stop a path that climbs.
#include "../scene/scene.h"
