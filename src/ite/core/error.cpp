#include "ite/core/error.hpp"
