(define (problem logistics-c2-l2-a1-p1-064)
  (:domain logistics)
  (:objects
    c0 c1 - city
    t0 t1 - truck
    a0 - airplane
    l0-0 l1-0 - airport
    l0-1 l1-1 - location
    p0 - package)
  (:init
    (in-city l0-0 c0)
    (in-city l0-1 c0)
    (in-city l1-0 c1)
    (in-city l1-1 c1)
    (at t0 l0-0)
    (at t1 l1-1)
    (at a0 l0-0)
    (at p0 l1-0))
  (:goal
    (and
      (at p0 l0-0))))
