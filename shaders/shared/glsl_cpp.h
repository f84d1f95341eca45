// Lets one header compile as GLSL 4.60 and as C++17. Only what the shared headers use.
#ifndef SM_GLSL_CPP_H
#define SM_GLSL_CPP_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace sm {
using uint = std::uint32_t;
using namespace glm;  // vec3, dot, min, clamp...: the GLSL names
}
#define SM_BEGIN namespace sm {
#define SM_END }
#define SM_CONST constexpr
#define SM_INLINE inline
// Array initialisers: GLSL writes T[N](...), C++ writes {...}.
#define SM_ARRAY(T, N) {
#define SM_ARRAY_END }
#define SM_OUT(T) T&
#define SM_INOUT(T) T&
#define SM_IN_ARRAY(T, name, N) const T(&name)[N]
#define SM_REF(T) uint64_t  // a buffer reference: a device address, or a host pointer on the CPU
#define SM_OUT_ARRAY(T, name, N) T(&name)[N]
#define SM_INOUT_ARRAY(T, name, N) T(&name)[N]
#define SM_DONT_UNROLL
#else
#define SM_BEGIN
#define SM_END
#define SM_CONST const
#define SM_INLINE
#define SM_ARRAY(T, N) T[N](
#define SM_ARRAY_END )
#define SM_OUT(T) out T
#define SM_INOUT(T) inout T
#define SM_IN_ARRAY(T, name, N) T name[N]
#define SM_REF(T) T
#define SM_OUT_ARRAY(T, name, N) out T name[N]
#define SM_INOUT_ARRAY(T, name, N) inout T name[N]
// A loop the compiler keeps a loop (GL_EXT_control_flow_attributes), for code that is not to be
// compiled once per iteration.
#define SM_DONT_UNROLL [[dont_unroll]]
#endif

#endif
