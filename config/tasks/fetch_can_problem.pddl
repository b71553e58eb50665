; Objects are the annotated world's own names, so actions look them up in the semantic map as they are.
(define (problem fetch-can-room73b2) (:domain fetch-can)
  (:objects room73b2-hitachi-fiesta-refrigerator room73b2-karimoku-table - furniture
            georgia-coffee-can - item
            fridge-front-spot table-front-spot - spot)
  (:init (spot-of fridge-front-spot room73b2-hitachi-fiesta-refrigerator)
         (spot-of table-front-spot room73b2-karimoku-table)
         (has-door room73b2-hitachi-fiesta-refrigerator)
         (in georgia-coffee-can room73b2-hitachi-fiesta-refrigerator) (hand-empty)
         (source room73b2-hitachi-fiesta-refrigerator) (destination room73b2-karimoku-table))
  (:goal (and (on georgia-coffee-can room73b2-karimoku-table)
              (not (door-open room73b2-hitachi-fiesta-refrigerator)))))
