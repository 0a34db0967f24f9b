; A small bundled example domain (written for ada): a robot fetches parts between rooms
; and assembles a gadget at a workbench. Used by `ada plan --example` and the tests.
(define (domain workshop)
  (:requirements :strips :typing :negative-preconditions :existential-preconditions)
  (:types room kind item - object part tool - item)
  (:constants Gear Spring Gadget - kind)
  (:predicates
    (at-robot ?r - room)
    (at ?x - item ?r - room)
    (holding ?x - item)
    (hand-empty)
    (connected ?a - room ?b - room)
    (workbench ?r - room)
    (kind-of ?x - part ?k - kind)
    (assembled ?x - part)
  )
  (:action move
    :parameters (?from - room ?to - room)
    :precondition (and (at-robot ?from) (connected ?from ?to))
    :effect (and (at-robot ?to) (not (at-robot ?from))))
  (:action pick
    :parameters (?x - item ?r - room)
    :precondition (and (at-robot ?r) (at ?x ?r) (hand-empty))
    :effect (and (holding ?x) (not (at ?x ?r)) (not (hand-empty))))
  (:action drop
    :parameters (?x - item ?r - room)
    :precondition (and (at-robot ?r) (holding ?x))
    :effect (and (at ?x ?r) (hand-empty) (not (holding ?x))))
  (:action assemble
    :parameters (?g - part ?s - part ?out - part ?t - tool ?r - room)
    :precondition (and (at-robot ?r) (workbench ?r) (holding ?t) (at ?g ?r) (at ?s ?r)
                       (kind-of ?g Gear) (kind-of ?s Spring) (kind-of ?out Gadget)
                       (not (assembled ?out)))
    :effect (and (assembled ?out) (at ?out ?r) (not (at ?g ?r)) (not (at ?s ?r))))
)
