;; A small refrigerator in the style of JSK's converted models: a body link of faces, a door link
;; placed with :newcoords and a handle link nested on the door, joined by a rotational joint.
(defclass mini-fridge-object
  :super cascaded-link
  :slots (door-joint handle-coords))
(defmethod mini-fridge-object
  (:init
   (&rest args &key (name "mini-hitachi-refrigerator") (pos (float-vector 0 0 0)) (rot (unit-matrix 3))
    &allow-other-keys)
   (let (bc body-link door-link handle-link)
     (send-super* :init :name name args)
     ;; body: the shell as one faceset
     (setq bc (list
               (instance faceset :init :faces
                         (list
                          (instance face :init :vertices
                                    (list (float-vector -275 -270 0) (float-vector 300 -270 0)
                                          (float-vector 300 270 0) (float-vector -275 270 0)))
                          (instance face :init :vertices
                                    (list (float-vector -275 -270 1450) (float-vector 300 -270 1450)
                                          (float-vector 300 270 1450) (float-vector -275 270 1450)))))))
     (dolist (b (cdr bc)) (send (car bc) :assoc b))
     (send (elt bc 0) :set-color #f(0.9 0.9 0.92))
     (setq body-link (instance bodyset-link :init (make-cascoords) :bodies bc :name :mini-fridge-body))
     ;; door: built at the origin, then placed on its hinge
     (setq bc (list (make-cube 40 540 1410)))
     (send (car bc) :locate #f(20 -270 705))
     (setq door-link (instance bodyset-link :init (make-cascoords) :bodies bc :name :mini-fridge-door))
     ;; handle: nested on the door, turned with rpy
     (setq bc (list (make-cube 22 30 400)))
     (setq handle-link (instance bodyset-link :init (make-cascoords) :bodies bc :name :mini-fridge-handle))
     (send handle-link :newcoords (make-coords :pos #f(51 -480 950) :rpy (list 0 0 0)))
     (send door-link :assoc handle-link)
     (send door-link :newcoords (make-coords :pos #f(300 270 20) :rot #2f((1 0 0) (0 1 0) (0 0 1))))
     (send body-link :assoc door-link)
     (send self :assoc body-link)
     (setq door-joint (instance rotational-joint :init :parent-link body-link :child-link door-link
                                :name :door-joint :axis :z :min 0 :max 110))
     (setq handle-coords (make-cascoords :pos #f(351 -210 970) :name "handle"))
     (send door-link :assoc handle-coords)
     (setq links (list body-link door-link handle-link))
     (setq joint-list (list door-joint))
     (send self :init-ending)
     (send self :move-to (make-coords :pos pos :rot rot) :world)
     self))
  (:handle () handle-coords))

(defun mini-fridge (&rest args) (instance* mini-fridge-object :init args))
(provide :mini-fridge-object)
