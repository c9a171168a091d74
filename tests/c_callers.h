/* The C calls of c_callers.c, for the C++ tests. */
#pragma once

#include <raypick/raypick.h>

#ifdef __cplusplus
extern "C" {
#endif

const char* c_result_string(int result);
rp_result c_select_rect(rp_scene scene, const rp_camera* camera, const float rect[4], int mode,
                        const rp_query* query, rp_id* ids, size_t capacity, size_t* count);

#ifdef __cplusplus
}
#endif
