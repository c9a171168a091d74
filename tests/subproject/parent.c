#include <raypick/raypick.h>

#include <stdio.h>

int main(void) {
  printf("raypick %u\n", (unsigned)rp_version());
  return 0;
}
