;; A miniature room in the form of JSK's scene files.  Its object files live in objects/, which the
;; readers find only through their search path (--objects-path).
(load "mini-fridge-object")
(require :mini-table-object "mini-table-object.l")
(require :mini-bin-object "mini-bin-object.l")
(require :mini-table-object "mini-table-object.l")  ; a second require loads nothing

(defclass mini-room-scene :super scene-model :slots ())
(defmethod mini-room-scene
  (:init
   (&rest args &key (name "mini-room"))
   (let ((fridge (mini-fridge)) (table (mini-table)) (bin (mini-bin)) (shelf (make-cube 300 800 1200)))
     (send fridge :transform (make-coords :pos (float-vector 3720 1480 0) :rot #2f((-1 0 0) (0 -1 0) (0 0 1))))
     (send fridge :translate #f(-100 -420 0) :world)
     (send table :newcoords (make-coords :pos #f(1500 1600 0) :rpy (list (deg2rad 30) 0 0)))
     (send bin :locate #f(500 -800 0) :world)
     (send bin :rotate (/ pi 6) :z)
     (send bin :rotate (deg2rad 5) :x :world)
     (send shelf :name "plain-shelf")
     (send shelf :locate #f(2000 -1000 600))
     (send-super
      :init :name name
      :objects
      (list fridge table bin shelf
            (make-cascoords :name "fridge-front-spot" :pos #f(2700 1060 0))
            (make-cascoords :name "table-front-spot" :pos #f(677 1125 0) :rpy (list (deg2rad 30) 0 0))
            (make-cascoords :name "bin-spot" :pos #f(500 -100 0) :rot #2f((0 1 0) (-1 0 0) (0 0 1))))))))

(defun mini-room () (instance mini-room-scene :init))
