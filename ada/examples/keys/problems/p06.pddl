(define (problem corridor-5-3) (:domain keys)
  (:objects r0 r1 r2 r3 r4 - room k0 k1 k2 - key)
  (:init (at r0) (door r0 r1) (door r1 r0) (door r1 r2) (door r2 r1) (door r2 r3) (door r3 r2) (door r3 r4) (door r4 r3) (locked r0 r1) (key-at k0 r0) (opens k0 r0 r1) (locked r1 r2) (key-at k1 r1) (opens k1 r1 r2) (locked r2 r3) (key-at k2 r2) (opens k2 r2 r3))
  (:goal (at r4)))
