/* Calls as a C program makes them, with enum arguments C++ could not hold: in C an enum is an
   int, and any value may be passed. */
#include "c_callers.h"

const char* c_result_string(int result) { return rp_result_string((rp_result)result); }

rp_result c_select_rect(rp_scene scene, const rp_camera* camera, const float rect[4], int mode,
                        const rp_query* query, rp_id* ids, size_t capacity, size_t* count) {
  return rp_select_rect(scene, camera, rect, (rp_select_mode)mode, query, ids, capacity, count);
}
