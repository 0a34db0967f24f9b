(define (problem corridor-3-1) (:domain keys)
  (:objects r0 r1 r2 - room k1 - key)
  (:init (at r0) (door r0 r1) (door r1 r0) (door r1 r2) (door r2 r1) (locked r1 r2) (key-at k1 r1) (opens k1 r1 r2))
  (:goal (and (at r2) (has k1))))
