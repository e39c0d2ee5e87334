; The trivial problem of bench/startup.py: two switches, one to turn on.
(define (problem switches-2)
  (:domain switches)
  (:objects s1 s2 - switch)
  (:init (off s1) (off s2))
  (:goal (on s1)))
