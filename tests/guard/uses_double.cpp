// Must NOT compile under the firmware flags: proves -mgeneral-regs-only rejects floating point.
int scale_by_one_and_a_half(int x) {
  double scaled = x * 1.5;
  return static_cast<int>(scaled);
}
