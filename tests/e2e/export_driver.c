/* The driver tests/e2e/check_export.py compiles with a C file from rollout or moe-run --export (MODEL_FILE,
 * its prefix NAME and UPPER, and KIND: 1 policy, 2 student, 3 gate, 4 selector). It reads commands on stdin:
 * "r" resets the state, "o" and the observation's floats runs a step (the selector: pushes it), "c" classifies
 * (the selector); it prints each step's action and joint targets (and a gate's weights), each classification's
 * whole-window flag and probabilities, one line each. */
#include <stdio.h>

#include MODEL_FILE

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define F(suffix) CAT(NAME, suffix)
#define M(suffix) CAT(UPPER, suffix)

static void print_floats(const char* tag, const float* v, int n) {
  int i;
  printf("%s", tag);
  for (i = 0; i < n; ++i) printf(" %.9g", (double)v[i]);
  printf("\n");
}

int main(void) {
  char cmd[8];
  float obs[M(_OBS_SIZE)];
  int i;
#if KIND == 4
  float probs[M(_CLASSES)];
  static F(_state) s;
  F(_reset)(&s);
#else
  float action[M(_ACTION_SIZE)], target[M(_ACTION_SIZE)];
#if KIND != 1
  static F(_state) s;
  F(_reset)(&s);
#endif
#endif
  while (scanf("%7s", cmd) == 1) {
    if (cmd[0] == 'r') {
#if KIND != 1
      F(_reset)(&s);
#endif
      continue;
    }
#if KIND == 4
    if (cmd[0] == 'c') {
      const int whole = F(_classify)(&s, probs);
      printf("whole %d\n", whole);
      print_floats("probs", probs, M(_CLASSES));
      continue;
    }
#endif
    for (i = 0; i < M(_OBS_SIZE); ++i)
      if (scanf("%f", &obs[i]) != 1) {
        fprintf(stderr, "export_driver: expected %d floats after 'o'\n", M(_OBS_SIZE));
        return 1;
      }
#if KIND == 4
    F(_push)(&s, obs);
#else
#if KIND == 1
    F(_step)(obs, action);
#else
    F(_step)(&s, obs, action);
#endif
    F(_joint_targets)(action, target);
    print_floats("action", action, M(_ACTION_SIZE));
    print_floats("target", target, M(_ACTION_SIZE));
#if KIND == 3
    print_floats("weights", s.weights, M(_EXPERTS));
#endif
#endif
  }
  return 0;
}
