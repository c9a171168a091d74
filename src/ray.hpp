// A world-space ray as raypick traces it: unit direction, valid for t in [tnear, tfar].
#pragma once

namespace rp {

struct Ray {
  float origin[3];
  float direction[3];
  float tnear;
  float tfar;
};

}  // namespace rp
