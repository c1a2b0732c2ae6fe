#pragma once
// A field of a shared parameter struct and its scene key: the one row from which the
// struct is read from a scene, compared between scenes and named in messages.
namespace voidwave {

template <class Struct>
struct SceneField {
  const char* key;  // e.g. "particles.diameter"
  double Struct::*member;
  const char* unit;  // SI
};

}  // namespace voidwave
