#include "ddmr/model.hpp"
