(define (problem corridor-4-1) (:domain keys)
  (:objects r0 r1 r2 r3 - room k2 - key)
  (:init (at r0) (door r0 r1) (door r1 r0) (door r1 r2) (door r2 r1) (door r2 r3) (door r3 r2) (locked r2 r3) (key-at k2 r2) (opens k2 r2 r3))
  (:goal (and (at r3) (has k2))))
