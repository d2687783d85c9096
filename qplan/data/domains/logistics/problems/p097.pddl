(define (problem logistics-c3-l2-a2-p3-097)
  (:domain logistics)
  (:objects
    c0 c1 c2 - city
    t0 t1 t2 - truck
    a0 a1 - airplane
    l0-0 l1-0 l2-0 - airport
    l0-1 l1-1 l2-1 - location
    p0 p1 p2 - package)
  (:init
    (in-city l0-0 c0)
    (in-city l0-1 c0)
    (in-city l1-0 c1)
    (in-city l1-1 c1)
    (in-city l2-0 c2)
    (in-city l2-1 c2)
    (at t0 l0-1)
    (at t1 l1-0)
    (at t2 l2-0)
    (at a0 l0-0)
    (at a1 l0-0)
    (at p0 l0-1)
    (at p1 l0-1)
    (at p2 l1-1))
  (:goal
    (and
      (at p0 l1-1)
      (at p1 l2-1)
      (at p2 l1-0))))
