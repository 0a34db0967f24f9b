(define (problem corridor-5-2) (:domain keys)
  (:objects r0 r1 r2 r3 r4 - room k1 k3 - key)
  (:init (at r0) (door r0 r1) (door r1 r0) (door r1 r2) (door r2 r1) (door r2 r3) (door r3 r2) (door r3 r4) (door r4 r3) (locked r1 r2) (key-at k1 r1) (opens k1 r1 r2) (locked r3 r4) (key-at k3 r3) (opens k3 r3 r4))
  (:goal (and (at r4) (has k3))))
