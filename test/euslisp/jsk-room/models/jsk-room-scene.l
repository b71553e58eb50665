;;
;;
;; the jsk-room fixture: a scene in the form of EusLisp's models/room73b2-scene.l
;;
(load "models/jsk-room-floor-object.l")
(load "models/jsk-room-fridge-object.l")
(load "models/jsk-room-table-object.l")
(load "models/jsk-room-shelf-object.l")
(load "models/jsk-room-shelf-object.l")
(load "models/jsk-room-cart-object.l")

(defclass jsk-room-scene
  :super scene-model
  :slots ())
(defmethod jsk-room-scene
  (:init
   (&rest args &key (name "jsk-room"))
   (let ()
     (send-super*
      :init :name name :objects
      (list
 (send (jsk-room-floor) :transform (make-coords :pos (float-vector 3000.0 0.0 0.0) :rot #2f((1.000000e+00 -0.000000e+00 0.0) (0.000000e+00 1.000000e+00 0.0) (0.0 0.0 1.0))))
 (send (jsk-room-fridge) :transform (make-coords :pos (float-vector 5600.0 1400.0 0.0) :rot #2f((-1.000000e+00 -1.224647e-16 0.0) (1.224647e-16 -1.000000e+00 0.0) (0.0 0.0 1.0))))
 (send (jsk-room-table) :transform (make-coords :pos (float-vector 3000.0 -1000.0 0.0) :rot #2f((1.000000e+00 -0.000000e+00 0.0) (0.000000e+00 1.000000e+00 0.0) (0.0 0.0 1.0))))
 (send (jsk-room-shelf) :transform (make-coords :pos (float-vector 1000.0 1700.0 0.0) :rot #2f((6.123234e-17 -1.000000e+00 0.0) (1.000000e+00 6.123234e-17 0.0) (0.0 0.0 1.0))))
 (send (jsk-room-shelf) :transform (make-coords :pos (float-vector 2000.0 1700.0 0.0) :rot #2f((6.123234e-17 -1.000000e+00 0.0) (1.000000e+00 6.123234e-17 0.0) (0.0 0.0 1.0))))
 (send (jsk-room-cart) :transform (make-coords :pos (float-vector 5300.0 -1400.0 0.0) :rot #2f((1.000000e+00 -0.000000e+00 0.0) (0.000000e+00 1.000000e+00 0.0) (0.0 0.0 1.0))))
 (make-cascoords :name "/eng2/7f/jsk-room-fridge-front" :pos (float-vector 4500.0 1400.0 0.0) :rot #2f((1.000000e+00 -0.000000e+00 0.0) (0.000000e+00 1.000000e+00 0.0) (0.0 0.0 1.0)))
 (make-cascoords :name "fridge-front-spot" :pos (float-vector 4600.0 1400.0 0.0) :rot #2f((1.000000e+00 -0.000000e+00 0.0) (0.000000e+00 1.000000e+00 0.0) (0.0 0.0 1.0)))
 (make-cascoords :name "table-front-spot" :pos (float-vector 3000.0 -200.0 0.0) :rot #2f((6.123234e-17 1.000000e+00 0.0) (-1.000000e+00 6.123234e-17 0.0) (0.0 0.0 1.0)))
 (make-cascoords :name "/eng2/7f/jsk-room-corner" :pos (float-vector 5500.0 -300.0 0.0) :rot #2f((6.123234e-17 -1.000000e+00 0.0) (1.000000e+00 6.123234e-17 0.0) (0.0 0.0 1.0)))
 (make-cascoords :name "init-spot" :pos (float-vector 500.0 0.0 0.0) :rot #2f((1.000000e+00 -0.000000e+00 0.0) (0.000000e+00 1.000000e+00 0.0) (0.0 0.0 1.0)))
       )
      args)
     ))
  )

(defun jsk-room (&rest args) (setq *jsk-room* (instance* jsk-room-scene :init args)))
