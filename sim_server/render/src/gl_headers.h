#pragma once
// GL 3.3+ core entry points straight from GLVND's libOpenGL (it exports them all), so no
// loader is needed.
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
