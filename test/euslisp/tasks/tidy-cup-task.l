#!/usr/bin/env roseus
;; A roseus task script written the way jsk_planning's pddl_planner demos are: the package reads it
;; as it is.  Take the cup from the cupboard, put it in the sink, come home with the cupboard shut.

(require :eus-pddl-client "package://pddl_planner/src/eus-pddl-client.l")
(require :pddl-result-graph "package://pddl_planner/src/pddl-result-graph.l")
(load "tidy-cup-helpers.l")

(setq *problem* (instance pddl-problem :init :name 'tidy_cup :domain 'kitchen))
;; HOME, CUPBOARD-FRONT and LOST are used by the domain's actions but declared only here
(send *problem* :objects
      '((HOME . spot)
        (CUPBOARD-FRONT . spot)
        (SINK-FRONT . spot)
        (LOST . spot)
        (CUP . item)))
(send *problem* :initial-condition '((AT HOME) (SHUT)))
(send *problem* :goal-condition '((IN-SINK CUP) (SHUT) (AT HOME)))

(setq *domain* (instance pddl-domain :init :name 'kitchen))
(send *domain* :requirements '(:typing))
(send *domain* :types '(item spot))
(send *domain* :predicates '((AT ?SPOT - spot) (HOLDING ?ITEM - item) (IN-SINK ?ITEM - item) (SHUT)))

(setq *action-list*
      (list
       (instance pddl-action :init
                 :name "move-to"
                 :parameters '((?FROM ?TO spot))
                 :precondition '((AT ?FROM) (NOT (= ?FROM LOST)) (NOT (= ?FROM ?TO)))
                 :effect '((AT ?TO) (NOT (AT ?FROM))))
       ;; losing the way happens anywhere but on the way home
       (instance pddl-action :init
                 :name "move-to_f"
                 :parameters '((?FROM ?TO spot))
                 :precondition '((AT ?FROM) (NOT (= ?TO HOME)) (NOT (= ?FROM ?TO)))
                 :effect '((AT LOST) (NOT (AT ?FROM))))
       (instance pddl-action :init
                 :name "relocalise"
                 :parameters '()
                 :precondition '((AT LOST))
                 :effect '((AT HOME) (NOT (AT LOST))))
       (instance pddl-action :init
                 :name "open-cupboard"
                 :parameters '()
                 :precondition '((AT CUPBOARD-FRONT) (SHUT))
                 :effect '((NOT (SHUT))))
       (instance pddl-action :init
                 :name "take"
                 :parameters '((?ITEM item))
                 :precondition '((AT CUPBOARD-FRONT) (NOT (SHUT)) (NOT (HOLDING ?ITEM)))
                 :effect '((HOLDING ?ITEM)))
       (instance pddl-action :init
                 :name "take_f"
                 :parameters '((?ITEM item))
                 :precondition '((AT CUPBOARD-FRONT) (NOT (SHUT)) (NOT (HOLDING ?ITEM)))
                 :effect '())
       (instance pddl-action :init
                 :name "shut-cupboard"
                 :parameters '()
                 :precondition '((AT CUPBOARD-FRONT) (NOT (SHUT)))
                 :effect '((SHUT)))
       (instance pddl-action :init
                 :name "put-in-sink"
                 :parameters '((?ITEM item))
                 :precondition '((AT SINK-FRONT) (HOLDING ?ITEM))
                 :effect '((IN-SINK ?ITEM) (NOT (HOLDING ?ITEM))))))
(dolist (act *action-list*)
  (send *domain* :add :action act))

(setq *failed-nodes* (list 'move-to))
(setq *graph*
      (pddl-plan-to-graph nil :domain *domain* :problem *problem* :failed-nodes *failed-nodes* :debug t))
(pprint *result*)

(when (and (ros::has-param "~display_graph")
           (ros::get-param "~display_graph"))
  (load "package://roseus_smach/src/pddl2smach.l")
  (setq *sm-inspect* (pddl-graph-to-smach *graph*))
  (unix::sleep 1)
  (send *sm-inspect* :reset-state))

(when (string= "__log:=" (subseq (car (last lisp::*eustop-argument*)) 0 7))
  (ros::exit))
