// The parsed scene file behind Scene::doc, for the toml-only parts of the app (scene.cpp,
// summary.cpp).
#pragma once
#include <toml++/toml.h>

#include "scene.hpp"

namespace app {

struct SceneDoc {
  toml::table table;
};

}  // namespace app
