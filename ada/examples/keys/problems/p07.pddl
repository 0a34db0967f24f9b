(define (problem corridor-6-2) (:domain keys)
  (:objects r0 r1 r2 r3 r4 r5 - room k2 k4 - key)
  (:init (at r0) (door r0 r1) (door r1 r0) (door r1 r2) (door r2 r1) (door r2 r3) (door r3 r2) (door r3 r4) (door r4 r3) (door r4 r5) (door r5 r4) (locked r2 r3) (key-at k2 r2) (opens k2 r2 r3) (locked r4 r5) (key-at k4 r4) (opens k4 r4 r5))
  (:goal (and (at r5) (has k4))))
