(define (problem corridor-2-1) (:domain keys)
  (:objects r0 r1 - room k0 - key)
  (:init (at r0) (door r0 r1) (door r1 r0) (locked r0 r1) (key-at k0 r0) (opens k0 r0 r1))
  (:goal (at r1)))
