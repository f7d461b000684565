// The core library: field, fibers, solver. No file I/O (see anemone/scene.hpp for scene files).
#pragma once

#include <anemone/builders.hpp>
#include <anemone/fiber.hpp>
#include <anemone/field.hpp>
#include <anemone/marine_snow.hpp>
#include <anemone/model.hpp>
#include <anemone/skin.hpp>
#include <anemone/timeline.hpp>
#include <anemone/track.hpp>
#include <anemone/world.hpp>
