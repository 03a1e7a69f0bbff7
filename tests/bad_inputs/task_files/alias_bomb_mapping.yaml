version: 1
tasks:
  - &t1 {instruction: x, plan: [a, a, a, a, a, a, a, a, a, a]}
  - &t2 [*t1, *t1, *t1, *t1, *t1, *t1, *t1, *t1, *t1, *t1]
  - &t3 [*t2, *t2, *t2, *t2, *t2, *t2, *t2, *t2, *t2, *t2]
  - &t4 [*t3, *t3, *t3, *t3, *t3, *t3, *t3, *t3, *t3, *t3]
  - &t5 [*t4, *t4, *t4, *t4, *t4, *t4, *t4, *t4, *t4, *t4]
  - &t6 [*t5, *t5, *t5, *t5, *t5, *t5, *t5, *t5, *t5, *t5]
  - &t7 [*t6, *t6, *t6, *t6, *t6, *t6, *t6, *t6, *t6, *t6]
