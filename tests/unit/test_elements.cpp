#include "shaders/shared/elements.h"
#include <gtest/gtest.h>
TEST(Elements, Placeholder) { EXPECT_EQ(sm::SM_FACE_COUNT[3], 6u); }
