#!/usr/bin/env roseus
;; A roseus task script with the rest of the constructs JSK's demos use: domain :constants,
;; equality, negative preconditions, imply / exists / forall, conditional effects, negative initial
;; literals, conditions added one by one, a copied problem, several planning calls (the task is the
;; first, as it stood then), add-failed-nodes with a stray keyword, an action named like a predicate,
;; package-qualified action functions, and a state machine run at the end.
(load "package://pddl_planner/src/pddl-result-graph.l")
(load "package://pddl_planner/src/eus-pddl-client.l")
#| the domain first,
   then the problems |#
(setq *domain* (instance pddl-domain :init :name 'errand))
(send *domain* :requirements '(:typing :equality :negative-preconditions :conditional-effects))
(send *domain* :types '(place thing door))
(send *domain* :constants '(KEY - thing MAIN-DOOR - door))
(send *domain* :predicates '((AT ?P - place) (CARRY ?T - thing) (OPEN ?D - door)
                             (LIES ?T - thing ?P - place) (BEHIND ?D - door ?P - place)))
(setq *actions*
      (list
       (instance pddl-action :init
                 :name "go"
                 :parameters '((?FROM ?TO place))
                 :precondition '((AT ?FROM) (NOT (= ?FROM ?TO))
                                 (forall (?D - door) (imply (BEHIND ?D ?TO) (OPEN ?D))))
                 :effect '((AT ?TO) (NOT (AT ?FROM))))
       (instance pddl-action :init
                 :name "pick"
                 :parameters '((?T thing))
                 :precondition '((exists (?P - place) (and (AT ?P) (LIES ?T ?P))) (NOT (CARRY ?T)))
                 :effect '((CARRY ?T) (forall (?P - place) (NOT (LIES ?T ?P)))))
       (instance pddl-action :init
                 :name "open"
                 :parameters '((?D door))
                 :precondition '((CARRY KEY) (NOT (OPEN ?D)))
                 :effect '((OPEN ?D)))
       ;; a jammed door: everything carried ends up on the hall floor
       (instance pddl-action :init
                 :name "open_f"
                 :parameters '((?D door))
                 :precondition '((CARRY KEY) (NOT (OPEN ?D)))
                 :effect '((forall (?T - thing) (when (CARRY ?T) (and (NOT (CARRY ?T)) (LIES ?T HALL))))))))
(dolist (action *actions*)
  (send *domain* :add :action action))

(setq *problem* (instance pddl-problem :init :name 'fetch-parcel :domain 'errand))
(send *problem* :objects '((HALL . place) (GARDEN . place) (SHED . place) (PARCEL . thing)))
(send *problem* :initial-condition '((AT HALL) (LIES KEY SHED) (NOT (OPEN MAIN-DOOR))))
(send *problem* :add :initial-condition '(LIES PARCEL GARDEN))
(dolist (place '(GARDEN))
  (send *problem* :add :initial-condition (list 'BEHIND 'MAIN-DOOR place)))
(send *problem* :goal-condition '((CARRY PARCEL) (AT HALL)))
(setq *problem-2* (copy-object *problem*))
(send *problem-2* :goal-condition '((AT GARDEN)))

(pprint (setq *result1* (solve-pddl-planning *domain* *problem* :debug nil)))
(send *problem* :goal-condition '((AT SHED)))
(pprint (setq *result2* (solve-pddl-planning *domain* *problem-2* :debug nil)))
(setq *graph* (make-graph-from-pddl-results (list *result1* *result2*) :node-name :pprint))
(setq *graph* (add-failed-nodes *result1* (list 'open :debug nil) :graph *graph*))
(send *graph* :write-to-pdf "errand.pdf")

(let ((ns (string-upcase (send *domain* :name))))
  (when (and ns (not (find-package ns)))
    (make-package ns)))
(defun ERRAND::go (from to)
  (format t ";; go [~a -> ~a]~%" from to) t)
(exec-smach-with-spin (convert-smach *graph*) nil :hz 1.0)
(ros::exit)
(a-function-nobody-defined)
