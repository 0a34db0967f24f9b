(define (problem workshop-1)
  (:domain workshop)
  (:objects
    hall store bench - room
    g1 s1 out1 - part
    wrench - tool
  )
  (:init
    (at-robot hall) (hand-empty)
    (connected hall store) (connected store hall) (connected hall bench) (connected bench hall)
    (workbench bench)
    (at g1 store) (at s1 store) (at wrench hall)
    (kind-of g1 Gear) (kind-of s1 Spring) (kind-of out1 Gadget)
  )
  (:goal (exists (?x - part) (and (kind-of ?x Gadget) (assembled ?x))))
)
