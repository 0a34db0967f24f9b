;; Keys and doors: walk between rooms, take keys, unlock doors.
(define (domain keys)
  (:requirements :strips :typing :negative-preconditions)
  (:types room key)
  (:predicates
    (at ?r - room)
    (door ?from - room ?to - room)
    (locked ?from - room ?to - room)
    (has ?k - key)
    (key-at ?k - key ?r - room)
    (opens ?k - key ?from - room ?to - room))
  (:action walk
    :parameters (?from - room ?to - room)
    :precondition (and (at ?from) (door ?from ?to) (not (locked ?from ?to)))
    :effect (and (at ?to) (not (at ?from))))
  (:action take
    :parameters (?k - key ?r - room)
    :precondition (and (at ?r) (key-at ?k ?r))
    :effect (and (has ?k) (not (key-at ?k ?r))))
  (:action unlock
    :parameters (?k - key ?from - room ?to - room)
    :precondition (and (at ?from) (has ?k) (opens ?k ?from ?to) (locked ?from ?to))
    :effect (not (locked ?from ?to))))
