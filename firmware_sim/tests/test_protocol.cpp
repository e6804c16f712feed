#include <doctest/doctest.h>

#include "protocol.hpp"
