; b on a on t1; t2 and t3 free.  Goal: a on t2 with b on it.
(define (problem naive-p01)
  (:domain naive-blocks)
  (:objects a b - block t1 t2 t3 - table)
  (:init (handempty) (on a t1) (on b a))
  (:goal (and (on a t2) (on b a))))
