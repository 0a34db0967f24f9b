(define (problem corridor-3-2) (:domain keys)
  (:objects r0 r1 r2 - room k0 k1 - key)
  (:init (at r0) (door r0 r1) (door r1 r0) (door r1 r2) (door r2 r1) (locked r0 r1) (key-at k0 r0) (opens k0 r0 r1) (locked r1 r2) (key-at k1 r1) (opens k1 r1 r2))
  (:goal (at r2)))
